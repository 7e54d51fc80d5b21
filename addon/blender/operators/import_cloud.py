"""File > Import > Point Cloud (infermod): read a cloud in the native core, then build it.

Thin by design: gather the properties, call cloud_pipeline.prepare_cloud (all native work),
then cloud_object.create_cloud_object (all bpy work), and report. Nothing is created in
bpy.data before the native work has succeeded, so a failed or cancelled import leaves the
scene as it was.

From the UI (the file browser's Import button, or invoke with a file named, as a drag and drop
does) the native work runs through modal_job in a worker thread: the status bar shows the
stage, Esc cancels, and the UI stays live while a large cloud's normals are estimated. A
script's call (execute) and the redo panel run it synchronously, so a script sees the object
when the call returns.
"""
import os
import time

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from ..cloud_object import create_cloud_object
from ..cloud_pipeline import ImportOptions, auto_point_radius, prepare_cloud
from ..modal_job import JobOperator, in_thread

FILE_FILTER = "*.ply;*.pcd;*.xyz;*.pts;*.txt;*.csv;*.asc"


class INFERMOD_OT_import_cloud(JobOperator, bpy.types.Operator, ImportHelper):
    """Import a point cloud (PLY, PCD, XYZ/text), estimating normals where the file has none"""

    bl_idname = "infermod.import_cloud"
    bl_label = "Import Point Cloud"
    bl_options = {'REGISTER', 'UNDO'}

    filename_ext = ".ply"
    filter_glob: StringProperty(default=FILE_FILTER, options={'HIDDEN'}, maxlen=255)

    estimate_normals: BoolProperty(
        name="Estimate Normals",
        description="Estimate normals (k-nearest-neighbor PCA) when the file has none; oriented "
                    "towards the file's viewpoint when it records one, else by propagation",
        default=True)
    k: IntProperty(
        name="Neighbors",
        description="Neighbors used for normal estimation and outlier statistics",
        default=16, min=3, max=256)
    voxel_size: FloatProperty(
        name="Voxel Size",
        description="Keep one point per voxel of this edge length, in file units (0 = off)",
        default=0.0, min=0.0, soft_max=1.0, precision=4, subtype='DISTANCE')
    remove_outliers: BoolProperty(
        name="Remove Outliers",
        description="Drop points whose mean distance to their neighbors is more than two "
                    "standard deviations above the average",
        default=False)
    point_radius: FloatProperty(
        name="Point Radius",
        description="Display radius of each point (0 = automatic, about half the point spacing)",
        default=0.0, min=0.0, soft_max=0.1, precision=4, subtype='DISTANCE')

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "estimate_normals")
        row = layout.row()
        row.active = self.estimate_normals or self.remove_outliers
        row.prop(self, "k")
        layout.prop(self, "voxel_size")
        layout.prop(self, "remove_outliers")
        layout.prop(self, "point_radius")

    _browsed = False  # invoke() opened the file browser; its Import button calls execute()

    def invoke(self, context, event):
        if self.filepath and os.path.isfile(self.filepath):  # a file named already (drag and drop)
            return JobOperator.invoke(self, context, event)
        self._browsed = True
        return ImportHelper.invoke(self, context, event)

    def execute(self, context):
        if self._browsed and not self.is_repeat():
            # The file browser's confirm: the same modal run as invoke() with a file named.
            self._browsed = False
            return JobOperator.invoke(self, context, None)
        return JobOperator.execute(self, context)

    def job(self, context):
        self._t0 = time.perf_counter()
        path = self.filepath
        opts = ImportOptions(estimate_normals=self.estimate_normals, k=self.k,
                             voxel_size=self.voxel_size, remove_outliers=self.remove_outliers)
        return in_thread(lambda progress: prepare_cloud(path, opts, progress=progress))

    def job_done(self, context, cloud):
        radius = self.point_radius if self.point_radius > 0.0 else auto_point_radius(cloud.positions)
        name = os.path.splitext(os.path.basename(self.filepath))[0] or "Cloud"
        create_cloud_object(context, name, cloud.positions, cloud.normals, cloud.colors, radius, cloud.viewpoint)
        kept = "" if len(cloud) == cloud.points_read else " (of %d read)" % cloud.points_read
        if cloud.dropped_invalid:
            kept += "; %d invalid (NaN) points dropped" % cloud.dropped_invalid
        self.report({'INFO'}, "Imported %d points%s from %s in %.2f s; normals: %s"
                    % (len(cloud), kept, os.path.basename(self.filepath),
                       time.perf_counter() - self._t0, cloud.normals_source))
        return {'FINISHED'}


#: The extensions a drag and drop into the 3D view imports (Blender 4.1+ file handlers).
DROP_EXTENSIONS = (".ply", ".pcd", ".xyz")

if hasattr(bpy.types, "FileHandler"):  # Blender 4.1+; 3.4 has no drag and drop of files into the view
    class INFERMOD_FH_import_cloud(bpy.types.FileHandler):
        bl_idname = "INFERMOD_FH_import_cloud"
        bl_label = "Point Cloud (infermod)"
        bl_import_operator = INFERMOD_OT_import_cloud.bl_idname
        bl_file_extensions = ";".join(DROP_EXTENSIONS)

        @classmethod
        def poll_drop(cls, context):
            return context.area is not None and context.area.type == 'VIEW_3D'

    FILE_HANDLERS = (INFERMOD_FH_import_cloud,)
else:
    FILE_HANDLERS = ()
