"""``python -m scenarios.wheel_unloading_study``: the speed × irregularity maps of
`scenarios.wheel_unloading_study.study`."""

from scenarios.wheel_unloading_study.study import main

raise SystemExit(main())
