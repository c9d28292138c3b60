"""``python -m scenarios.braking_study``: the braking study of `scenarios.braking_study.study`."""

from scenarios.braking_study.study import main

raise SystemExit(main())
