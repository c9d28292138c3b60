"""The installed version of the ``frame-vsi`` distribution (fe_frame, exudyn_models and scenarios ship together)."""

from __future__ import annotations

from importlib import metadata

#: Distribution name in pyproject.toml.
DISTRIBUTION = "frame-vsi"


def package_version() -> str:
    """``frame-vsi``'s version from its installed metadata, or "0+unknown" when run from a source tree not installed.

    The pyproject ``version`` is the single source; "0+unknown" (a valid PEP 440 local
    version) says that the source is not installed rather than guessing a number.
    """
    try:
        return metadata.version(DISTRIBUTION)
    except metadata.PackageNotFoundError:
        return "0+unknown"
