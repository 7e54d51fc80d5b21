"""Pile, Settle and Push's options, declared once for the operators (operators/pile.py) and for
the Infer sidebar's Pile & Export panel (INFERMOD_PG_pile, scene.infermod_pile, which keeps
the main ones and copies them onto the operator its buttons run), so a default or a
description cannot differ between the two."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from .pile.sim import SHAPES


def shared_properties():
    """Fresh definitions of the options all three operators have (annotations must not share them)."""
    return {
        "shape": EnumProperty(name="Collision", items=SHAPES, default='CONVEX_HULL',
                              description="Collision shape of each object (an object's "
                              "'infermod_shape' custom property overrides it)"),
        "density": FloatProperty(name="Density", default=500.0, min=1e-3, unit='NONE',
                                 description="kg/m^3; mass = mesh volume x density"),
        "friction": FloatProperty(name="Friction", default=0.5, min=0.0, max=1.0),
        "restitution": FloatProperty(name="Bounciness", default=0.0, min=0.0, max=1.0),
        "decompose_threshold": FloatProperty(name="Concavity", default=0.05, min=0.01, max=1.0,
                                             description="CoACD concavity threshold (smaller = more pieces)"),
        "max_pieces": IntProperty(name="Max Pieces", default=12, min=1, max=64),
        "rest_speed": FloatProperty(name="Rest Speed", default=0.05, min=0.0,
                                    description="m/s: at rest when every object is slower for Rest Frames frames"),
        "rest_frames": IntProperty(name="Rest Frames", default=10, min=1),
        "frame_limit": IntProperty(name="Frame Limit", default=250, min=2, description="Frames per batch at most"),
        "linear_damping": FloatProperty(name="Damping", default=0.1, min=0.0, max=1.0,
                                        description="Linear velocity lost per second"),
        "angular_damping": FloatProperty(name="Spin Damping", default=0.6, min=0.0, max=1.0,
                                         description="Angular velocity lost per second (stops rocking)"),
        "substeps": IntProperty(name="Substeps", default=20, min=1, max=100,
                                description="Simulation steps per frame (fewer: faster, objects sink under load)"),
        "seed": IntProperty(name="Seed", default=0, min=0),
        "collection": StringProperty(name="Collection", default="",
                                     description="Use this collection's meshes instead of the selection"),
    }


def pile_properties():
    """Fresh definitions of the options only Pile has."""
    return {
        "batch_size": IntProperty(name="Batch Size", default=1, min=0,
                                  description="Objects dropped together (0 = all at once)"),
        "gap": FloatProperty(name="Drop Gap", default=0.1, min=0.0, unit='LENGTH',
                             description="Height above the heap's top to drop from"),
        "jitter": FloatProperty(name="Jitter", default=0.15, min=0.0, max=1.0,
                                description="Random horizontal offset, fraction of the object size"),
        "random_rotation": BoolProperty(name="Random Rotation", default=True),
        "ground": BoolProperty(name="Add Ground", default=True,
                               description="A temporary passive ground at Ground Height (drawn as its bounds, removed after the run)"),
        "ground_z": FloatProperty(name="Ground Height", default=0.0, unit='LENGTH'),
    }


#: The options the panel keeps in the scene, by operator (Settle has no ground or batches).
PANEL_OPTIONS = {
    "infermod.pile": ("shape", "batch_size", "frame_limit", "density", "friction", "ground"),
    "infermod.settle": ("shape", "density", "friction"),
    "infermod.push": ("shape", "frame_limit", "density", "friction", "ground"),
}


def _panel_properties():
    props = dict(shared_properties(), **pile_properties())
    names = sorted({n for names in PANEL_OPTIONS.values() for n in names})
    return {n: props[n] for n in names}


class INFERMOD_PG_pile(bpy.types.PropertyGroup):
    """The Infer panel's Pile settings (scene.infermod_pile), passed to the operators."""

    __annotations__ = _panel_properties()


def copy_panel_settings(settings, idname, op):
    """The panel's settings onto the properties of the operator button it draws."""
    for name in PANEL_OPTIONS[idname]:
        setattr(op, name, getattr(settings, name))
