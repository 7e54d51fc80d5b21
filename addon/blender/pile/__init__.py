"""Pile: rigid-body heaps with proper collision shapes, and engine-ready export (dissertation Ch. V).

- ``logic``: rest detection, drop layout, collision-piece naming (numpy only, no bpy).
- ``decompose``: approximate convex decomposition through CoACD from PyPI (no bpy).
- ``sim``: the Blender side: rigid-body set-up, the stepping job shared by execute() and modal(),
  snapshot/restore so a cancel or failure leaves the scene as it was.
- ``export``: glTF 2.0 / COLLADA / USD with ``UCX_<name>_NN`` collision nodes.
- ``export_headless``: ``blender -b file.blend --python .../export_headless.py -- out.glb``.
"""
