"""Reconstruct's options, declared once for the operator (infermod.reconstruct, which has them
all) and for the Infer panel's settings (INFERMOD_PG_reconstruct, scene.infermod_reconstruct,
which has those the panel offers and copies onto the operator it runs), so a default or a
description cannot differ between the two.

The defaults are the core's (core.ReconstructOptions); the operator turns these properties into
core.ReconstructOptions in one method (operators/reconstruct.py, ``_options``).
"""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

#: The core option (core.ReconstructOptions key) each property sets; the operator copies them
#: over, and tests/blender/test_reconstruct.py checks that the defaults are the core's.
CORE_KEYS = {"delta_fraction": "templates.delta_fraction", "ring": "search.ring", "tol_root": "search.tol_root",
             "tol_ring": "search.tol_ring", "removal": "remove.mode", "ground": "prepare.ground",
             "estimate_scale": "structure.estimate_scale", "max_objects": "search.max_objects", "sweep": "sweep.enabled",
             "seed": "seed"}

#: Share of the points the dominant plane must hold for Ground "Auto" to remove it: the core's
#: prepare.ground_min_fraction, repeated here because the texts are made before the native
#: module may be loaded (tests/blender/test_reconstruct.py checks it against the core).
GROUND_AUTO_SHARE = 0.3

OUTPUTS = [('SOLID', "Solid", "Each object's closed mesh rebuilt from the template's placed patches "
                                "(the dissertation's Algorithm 4: edges rounded)"),
           ('FACES', "Faces", "Each object's closed mesh made of the template's own faces, holes capped, at its pose "
                              "(sharp edges and flat faces kept; a mesh of its own)"),
           ('INSTANCE', "Instance", "The template's own mesh data (shared) at each object's pose")]
#: The core's solid.mesh for each output that builds solids.
SOLID_MESH = {'SOLID': "samples", 'FACES': "faces"}
REMOVALS = [('surface', "Surface", "Points near the posed surface leave the cloud (accurate)"),
            ('box', "Box", "Points inside the posed bounding box leave the cloud (fast)")]
UNITS = [('auto', "Auto", "Read each template's units off its size against the cloud's (the factor is reported)"),
         ('m', "m", "The template meshes are in meters"), ('cm', "cm", "The template meshes are in centimeters"),
         ('mm', "mm", "The template meshes are in millimeters"), ('in', "in", "The template meshes are in inches")]
#: A template object's own units, overriding Template Units for it: a custom property holding
#: one of the UNITS keys (or a factor, as text).
UNITS_PROPERTY = "infermod_units"
GROUNDS = [('auto', "Auto", "Remove the dominant plane when it holds at least %d%% of the points"
            % round(100 * GROUND_AUTO_SHARE)),
           ('on', "On", "Always remove the dominant plane"), ('off', "Off", "Keep every point")]


def _option_properties():
    """Fresh property definitions by name (a class's annotations must not share them)."""
    return {
        "output": EnumProperty(name="Output", items=OUTPUTS, default='FACES'),
        "step": BoolProperty(name="Step Mode", default=False,
                             description="Accept (Enter) or reject (Backspace) each object before it is kept"),
        "delta_fraction": FloatProperty(name="Support Radius", default=0.05, min=0.001, max=1.0, precision=3,
                                        description="Support radius delta as a fraction of each template's diagonal"),
        "ring": IntProperty(name="Ring", default=2, min=0, max=2, description="Ring size r_max of Eq. 3.9"),
        "tol_root": FloatProperty(name="Root Tolerance", default=0.0, min=0.0, max=1.0,
                                  description="Starting root tolerance (0 = calibrated per template)"),
        "tol_ring": FloatProperty(name="Ring Tolerance", default=0.0, min=0.0, max=1.0,
                                  description="Starting ring tolerance (0 = calibrated per template)"),
        "removal": EnumProperty(name="Removal", items=REMOVALS, default='surface'),
        "ground": EnumProperty(name="Ground", items=GROUNDS, default='auto'),
        "units": EnumProperty(name="Template Units", items=UNITS, default='auto',
                              description="Units of the template meshes (Auto: the add-on preferences' "
                                          "Template Units, Auto there too unless set; a template object's '%s' "
                                          "property overrides it for that template)" % UNITS_PROPERTY),
        "estimate_scale": BoolProperty(name="Estimate Scale", default=False, description="Refine each object's scale"),
        "max_objects": IntProperty(name="Max Objects", default=0, min=0,
                                   description="Stop after this many (0 = no limit)"),
        "sweep": BoolProperty(name="Point-Pair Sweep", default=True,
                              description="After the patch search, look for sparsely scanned objects in the "
                                          "leftover clusters"),
        "seed": IntProperty(name="Seed", default=1, min=0),
        "use_cache": BoolProperty(name="Use Cache", default=True,
                                  description="Reuse stored template analyses when the mesh and parameters are "
                                              "unchanged"),
    }


#: Every option, in the order the operator's redo panel shows them.
OPTIONS = tuple(_option_properties())
#: The options the panel keeps in the scene and copies onto the operator it runs.
PANEL_OPTIONS = ("output", "step", "ring", "removal", "ground", "units", "max_objects", "sweep")


def with_options(*names):
    """Class decorator: adds the named options (all when none are named) to the class's
    properties, after those it declares itself."""
    def add(cls):
        props = _option_properties()
        annotations = cls.__dict__.get("__annotations__")
        if annotations is None:  # never write into a base class's annotations
            annotations = {}
            cls.__annotations__ = annotations
        for name in names or OPTIONS:
            annotations[name] = props[name]
        return cls
    return add


@with_options(*PANEL_OPTIONS)
class INFERMOD_PG_reconstruct(bpy.types.PropertyGroup):
    """The Infer panel's Reconstruct settings (scene.infermod_reconstruct), passed to the operator."""

    templates: bpy.props.PointerProperty(name="Templates", type=bpy.types.Collection,
                                         description="Collection whose mesh objects are the templates")


def copy_panel_settings(settings, op):
    """The panel's settings onto the operator properties of the button it draws."""
    op.collection = settings.templates.name if settings.templates is not None else ""
    for name in PANEL_OPTIONS:
        setattr(op, name, getattr(settings, name))

