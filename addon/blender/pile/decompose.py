"""Approximate convex decomposition via CoACD (PyPI ``coacd``, MIT). No bpy here.

How CoACD is found, first hit wins:
1. ``import coacd`` (Blender 4.2+ extension: the wheel listed in blender_manifest.toml is
   installed into the extension's site-packages; or any site-packages Blender's Python sees).
2. A ``wheels/coacd-*.whl`` shipped inside the add-on (the same zip installed as a legacy add-on
   in Blender 3.4-4.1): unpacked once into ``<add-on>/_site/`` and put on sys.path. The wheel is
   ``cp39-abi3`` and loads its library with ctypes, so it needs no compiler and fits numpy 1.24
   (Debian's Blender) and 1.26 (bpy 4.5).
Otherwise :func:`available` is False with the reason in :func:`unavailable_reason` and callers
fall back to a single convex hull.
"""
from __future__ import annotations

import glob
import os
import sys
import zipfile
from typing import List, Optional, Tuple

import numpy as np

ADDON_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_coacd = None
_reason: Optional[str] = None


def _unpack_shipped_wheel() -> Optional[str]:
    wheels = sorted(glob.glob(os.path.join(ADDON_DIR, "wheels", "coacd-*.whl")))
    if not wheels:
        return None
    site = os.path.join(ADDON_DIR, "_site")
    marker = os.path.join(site, os.path.basename(wheels[-1]) + ".unpacked")
    if not os.path.exists(marker):
        os.makedirs(site, exist_ok=True)
        with zipfile.ZipFile(wheels[-1]) as zf:
            zf.extractall(site)
        open(marker, "w").close()
    return site


def load():
    """The coacd module, or None (see unavailable_reason())."""
    global _coacd, _reason
    if _coacd is not None or _reason is not None:
        return _coacd
    try:
        import coacd  # noqa: F401
        _coacd = coacd
    except ImportError:
        try:
            site = _unpack_shipped_wheel()
        except OSError as e:
            site, _reason = None, "could not unpack the shipped CoACD wheel: %s" % e
        if site is not None:
            if site not in sys.path:
                sys.path.append(site)
            try:
                import coacd  # noqa: F401,F811
                _coacd = coacd
            except (ImportError, OSError) as e:
                _reason = "CoACD from the shipped wheel does not import: %s" % e
        elif _reason is None:
            _reason = ("CoACD is not installed (pip install coacd into Blender's Python, or use "
                       "the add-on zip built with its wheel)")
    except OSError as e:  # the wheel's native library failed to load
        _reason = "CoACD does not load: %s" % e
    if _coacd is not None:
        _coacd.set_log_level("error")
    return _coacd


def available() -> bool:
    return load() is not None


def unavailable_reason() -> Optional[str]:
    load()
    return _reason


def decompose(vertices: np.ndarray, triangles: np.ndarray, threshold: float = 0.05,
              max_pieces: int = 16, seed: int = 0) -> List[Tuple[np.ndarray, np.ndarray]]:
    """Convex pieces [(vertices (V, 3) float64, triangles (F, 3) int32)] of a closed mesh.

    ``threshold``: CoACD's concavity bound (0.01 fine .. 1 coarse, relative to the mesh size);
    ``max_pieces``: upper bound on the piece count (-1 = unbounded). Raises RuntimeError when
    CoACD is missing (check available() first) and ValueError on an empty mesh."""
    mod = load()
    if mod is None:
        raise RuntimeError(_reason)
    v = np.ascontiguousarray(vertices, dtype=np.float64).reshape(-1, 3)
    t = np.ascontiguousarray(triangles, dtype=np.int32).reshape(-1, 3)
    if len(v) < 4 or len(t) < 4:
        raise ValueError("convex decomposition needs a closed mesh, got %d vertices and %d "
                         "triangles" % (len(v), len(t)))
    # Search settings below CoACD's defaults (150 iterations, 20 nodes, 2000 samples): about
    # 3x faster with pieces that still follow the holes of a torus or a bent pipe.
    parts = mod.run_coacd(mod.Mesh(v, t), threshold=float(threshold), max_convex_hull=int(max_pieces),
                          preprocess_mode="off", mcts_iterations=40, mcts_nodes=10,
                          resolution=800, seed=int(seed))
    return [(np.asarray(pv, np.float64), np.asarray(pt, np.int32)) for pv, pt in parts]
