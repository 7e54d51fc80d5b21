"""File > Import > Point Cloud (infermod): read a cloud in the native core, then build it.

Thin by design: gather the properties, call cloud_pipeline.prepare_cloud (all native work),
then cloud_object.create_cloud_object (all bpy work), and report. Nothing is created in
bpy.data before the native work has succeeded, so a failed import leaves the scene as it was.
"""
import os
import time

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from ..cloud_object import create_cloud_object
from ..cloud_pipeline import ImportOptions, auto_point_radius, prepare_cloud
from ..errors import error_text, user_error_types
from ..preferences import apply_threads

FILE_FILTER = "*.ply;*.pcd;*.xyz;*.pts;*.txt;*.csv;*.asc"


class INFERMOD_OT_import_cloud(bpy.types.Operator, ImportHelper):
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

    def execute(self, context):
        wm = context.window_manager
        t0 = time.perf_counter()
        apply_threads()
        opts = ImportOptions(estimate_normals=self.estimate_normals, k=self.k,
                             voxel_size=self.voxel_size, remove_outliers=self.remove_outliers)
        wm.progress_begin(0, 1000)
        try:
            cloud = prepare_cloud(self.filepath, opts,
                                  progress=lambda f, _msg: wm.progress_update(int(1000 * f)))
            radius = self.point_radius if self.point_radius > 0.0 else auto_point_radius(cloud.positions)
            name = os.path.splitext(os.path.basename(self.filepath))[0] or "Cloud"
            create_cloud_object(context, name, cloud.positions, cloud.normals, cloud.colors, radius, cloud.viewpoint)
        except user_error_types() as e:
            self.report({'ERROR'}, error_text(e))
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        kept = "" if len(cloud) == cloud.points_read else " (of %d read)" % cloud.points_read
        if cloud.dropped_invalid:
            kept += "; %d invalid (NaN) points dropped" % cloud.dropped_invalid
        self.report({'INFO'}, "Imported %d points%s from %s in %.2f s; normals: %s"
                    % (len(cloud), kept, os.path.basename(self.filepath),
                       time.perf_counter() - t0, cloud.normals_source))
        return {'FINISHED'}

