"""Operators: each gathers bpy data, calls one pure function, and writes the result back."""
