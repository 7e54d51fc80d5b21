"""The add-on's preferences (Edit > Preferences > Add-ons > infermod): where template analyses
are cached, how many threads the core may use, the template units Reconstruct assumes, and a
link to the user guide.

Other modules read them through the small functions below, which fall back to the built-in
defaults when the preferences are not there (the add-on's classes not registered yet, or bpy
run without the add-on enabled, as some benchmarks do).
"""
import os

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from .reconstruct_settings import UNITS

#: The add-on's top package: "infermod" as a legacy add-on, "bl_ext.<repo>.infermod" as an
#: extension. AddonPreferences.bl_idname must be exactly that name.
ADDON_PACKAGE = __package__.rpartition(".")[0]
#: The user guide shipped inside the add-on (build_addon.py copies docs/addon.md there).
GUIDE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs", "addon.md")
#: The environment variable the core reads for its thread count (0 or unset: all cores).
THREADS_VARIABLE = "INFERMOD_THREADS"
_threads_from_environment = os.environ.get(THREADS_VARIABLE)


def _threads_changed(self, _context):
    apply_threads()


class INFERMOD_AP_preferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    cache_folder: StringProperty(
        name="Analysis Cache", subtype='DIR_PATH', default="",
        description="Folder for the template analyses Analyze Template and Reconstruct reuse "
                    "(empty: a folder in the system's temporary directory)")
    threads: IntProperty(
        name="Threads", default=0, min=0, max=256, update=_threads_changed,
        description="Threads the core may use (0: all cores). Takes effect before the first "
                    "Reconstruct, Generate or import of a session; later changes need a restart")
    default_units: EnumProperty(
        name="Template Units", items=UNITS, default='auto',
        description="Units Reconstruct assumes for template meshes when its own Template Units "
                    "is Auto")

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "cache_folder")
        row = layout.row()
        row.prop(self, "threads")
        row.prop(self, "default_units")
        row = layout.row()
        row.enabled = os.path.isfile(GUIDE)
        row.operator("wm.path_open", text="User Guide", icon='HELP').filepath = GUIDE


def preferences():
    """The add-on's preferences, or None when they are not registered."""
    addon = bpy.context.preferences.addons.get(ADDON_PACKAGE)
    return getattr(addon, "preferences", None) if addon is not None else None


def cache_folder() -> str:
    """The cache folder the user chose (absolute), or "" for the default."""
    prefs = preferences()
    folder = getattr(prefs, "cache_folder", "") if prefs is not None else ""
    return bpy.path.abspath(folder) if folder else ""


def default_units() -> str:
    prefs = preferences()
    return getattr(prefs, "default_units", 'auto') if prefs is not None else 'auto'


def apply_threads():
    """Sets INFERMOD_THREADS from the preference (the binding has no thread setting of its own;
    the core reads the variable when it first starts its thread pool). Threads 0 puts back
    what the environment had when Blender started."""
    prefs = preferences()
    threads = getattr(prefs, "threads", 0) if prefs is not None else 0
    if threads > 0:
        os.environ[THREADS_VARIABLE] = str(threads)
    elif _threads_from_environment is not None:
        os.environ[THREADS_VARIABLE] = _threads_from_environment
    else:
        os.environ.pop(THREADS_VARIABLE, None)
