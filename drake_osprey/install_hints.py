"""How to install an optional extra, phrased for how this package was installed (a message
that names a missing optional package says it; the command line and the engine use it)."""

from __future__ import annotations

__all__ = ["install_hint"]


def install_hint(extra: str, packages) -> str:
    """The pip command that installs ``packages`` for how this package was installed.

    An editable install (a checkout) gets ``pip install -e "<checkout>[extra]"``; a wheel,
    an sdist or a plain source tree on PYTHONPATH gets the packages by name.
    """
    import importlib.metadata
    import json
    from pathlib import Path
    from urllib.parse import unquote, urlparse

    by_name = "pip install " + " ".join(
        f'"{p}"' if any(c in p for c in "<>=") else p for p in packages
    )
    try:
        text = importlib.metadata.distribution("drake-osprey").read_text("direct_url.json")
        info = json.loads(text) if text else {}
    except (importlib.metadata.PackageNotFoundError, ValueError):
        return by_name
    if not info.get("dir_info", {}).get("editable"):
        return by_name
    checkout = Path(unquote(urlparse(info.get("url", "")).path))
    here = Path(__file__).resolve().parents[1]
    if checkout.resolve() != here:
        return by_name  # another checkout is installed; this one runs from PYTHONPATH
    return f'pip install -e "{checkout}[{extra}]"'
