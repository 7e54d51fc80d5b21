"""Where template analyses are kept between runs: one prior library file that Analyze Template
and Reconstruct share, so a template analyzed by one is not analyzed again by the other (the
core keys each entry by mesh and parameters)."""
import os
import tempfile

from .preferences import cache_folder


def cache_path() -> str:
    """The prior library file, in the add-on preferences' cache folder when one is set, else in
    the system's temporary folder (made on first use)."""
    folder = cache_folder() or os.path.join(tempfile.gettempdir(), "infermod")
    os.makedirs(folder, exist_ok=True)
    return os.path.join(folder, "template_priors.bin")
