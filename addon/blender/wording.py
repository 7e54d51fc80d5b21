"""Plain words for reports: counts with their nouns, lengths in the scene's units, and the core's stop
reasons said for users."""


def count(n: int, noun: str, plural: str = "") -> str:
    """ "1 object", "2 objects", "0 objects"."""
    return "%d %s" % (n, noun if n == 1 else (plural or noun + "s"))


#: The core's stop reasons (ReconstructStats.stop_reason), as a user would say them.
STOP_REASONS = {
    "tolerance floor reached": "searched the whole cloud",
    "a tolerance step found nothing": "searched the whole cloud",
    "max_objects reached": "stopped at Max Objects",
    "too few points left": "too few points left",
    "time limit reached": "stopped at the Time Limit",
    "not a surface": "not a surface (its points fill a volume): nothing searched",
}


def stop_reason(reason: str) -> str:
    return STOP_REASONS.get(reason, reason)


def length_text(value: float, unit_settings) -> str:
    """A length in the scene's units, as Blender writes it (0.00012 with metric units: "0.12 mm")."""
    if unit_settings.system == 'NONE':
        return "%.3g" % value
    import bpy
    return bpy.utils.units.to_string(unit_settings.system, 'LENGTH', value * unit_settings.scale_length, precision=3)
