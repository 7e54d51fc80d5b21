"""Where template analyses are kept between runs: one prior library file that Analyze Template
and Reconstruct share, so a template analyzed by one is not analyzed again by the other (the
core keys each entry by mesh and parameters)."""
import os
import tempfile


def cache_path() -> str:
    """The prior library file, in the system's temporary folder (made on first use)."""
    folder = os.path.join(tempfile.gettempdir(), "infermod")
    os.makedirs(folder, exist_ok=True)
    return os.path.join(folder, "template_priors.bin")
