"""``python -m scenarios.wheel_unloading``: the speed × irregularity maps of `scenarios.wheel_unloading.study`."""

from scenarios.wheel_unloading.study import main

raise SystemExit(main())
