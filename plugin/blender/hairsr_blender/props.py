# SPDX-License-Identifier: GPL-3.0-or-later
"""The panel's settings (stored on the scene) and the cache link of imported hair objects."""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, IntProperty,
                       PointerProperty, StringProperty)

METHODS = (
    ("sr", "SR network", "The super-resolution network (default)"),
    ("field", "Field", "Bilinear upsampling of the guide field (no network)"),
    ("interp", "Interpolate", "DCC child-hair interpolation: 4 nearest guides (raw)"),
    ("interp-ftl", "Interpolate + FTL", "Interpolation followed by length and collision projection"),
    ("follow", "Follow", "TressFX follow hairs"),
    ("paper", "Paper", "The seed paper's quad blend"),
    ("paper-tri", "Paper (triangles)", "The seed paper's blend over triangles"),
    ("delaunay", "Delaunay", "Guide deformations interpolated over their Delaunay triangulation"),
    ("sim", "Full simulation", "Simulate every dense strand (slow; the ground truth)"),
)


def _is_hair(self, ob):
    if ob.type == "CURVES":
        return True
    return ob.type == "MESH" and any(p.settings.type == "HAIR" for p in ob.particle_systems)


def _is_mesh(self, ob):
    return ob.type == "MESH"


def _is_armature(self, ob):
    return ob.type == "ARMATURE"


class HairsrColliderItem(bpy.types.PropertyGroup):
    object: PointerProperty(name="Object", type=bpy.types.Object, poll=_is_mesh,
                            description="The collider (its evaluated mesh at the first frame)")
    shape: EnumProperty(
        name="Shape", default="MESH",
        items=(("MESH", "Mesh", "The mesh itself, as a level set (exact, slower to build)"),
               ("SPHERE", "Sphere", "The mesh's bounding sphere (cheap)"),
               ("CAPSULE", "Capsule", "A capsule along the mesh's longest local axis (cheap)")))
    attach: EnumProperty(
        name="Motion", default="AUTO",
        items=(("AUTO", "Automatic", "Deforming when its mesh deforms over the range (Shape "
                                     "Mesh), else head when it moves with the head, static when it "
                                     "never moves, else its own per-frame motion"),
               ("STATIC", "Static", "Fixed in the world"),
               ("HEAD", "Head", "Follows the head's motion"),
               ("OWN", "Own", "Its own per-frame rigid motion"),
               ("DEFORMING", "Deforming", "Its evaluated mesh on every frame (armature, shape keys, modifiers): "
                                          "one OBJ per frame, a level set rebuilt per frame (Shape Mesh only)")))


class HairsrSettings(bpy.types.PropertyGroup):
    hair_object: PointerProperty(name="Hair", type=bpy.types.Object, poll=_is_hair,
                                 description="A hair Curves object, or a mesh with particle hair")
    particle_system: StringProperty(name="Particle system", default="",
                                    description="Hair particle system of a mesh (empty: the first one)")
    surface_object: PointerProperty(name="Surface", type=bpy.types.Object, poll=_is_mesh,
                                    description="The scalp mesh. Empty: the Curves object's surface, or the "
                                                "particle emitter")
    scalp_mode: EnumProperty(
        name="Scalp", default="AUTO",
        items=(("AUTO", "Automatic", "An open surface is the scalp patch; a closed one is a head whose faces "
                                     "near the roots hairsr takes"),
               ("PATCH", "Surface is the scalp", "The surface mesh is the scalp patch (open, disk-like)"),
               ("FIND", "Faces near roots", "The surface is the head collider; hairsr takes the faces near the "
                                            "roots as the scalp")))
    head_source: EnumProperty(
        name="Head motion", default="SURFACE",
        items=(("SURFACE", "Surface object", "The surface object's world transform, per frame"),
               ("OBJECT", "Object", "Another object's world transform, per frame"),
               ("BONE", "Bone", "A bone's pose, per frame"),
               ("NONE", "None", "The head stays still")))
    head_object: PointerProperty(name="Head object", type=bpy.types.Object)
    head_armature: PointerProperty(name="Armature", type=bpy.types.Object, poll=_is_armature)
    head_bone: StringProperty(name="Bone", default="")
    colliders: CollectionProperty(type=HairsrColliderItem)
    collider_index: IntProperty(default=0)

    deforming_colliders: BoolProperty(
        name="Deforming colliders", default=True,
        description="Export a mesh collider whose evaluated mesh changes over the frame range (armature, shape "
                    "keys, deforming modifiers) as one mesh per frame; off: rigid at the first frame")

    use_scene_range: BoolProperty(name="Scene frame range", default=True,
                                  description="Bake the scene's frame range; the first frame is the rest pose")
    frame_start: IntProperty(name="Start", default=1)
    frame_end: IntProperty(name="End", default=48)

    method: EnumProperty(name="Method", items=METHODS, default="sr",
                         description="How dense strands are made from the simulated guides")
    model: StringProperty(name="Model", subtype="FILE_PATH", default="",
                          description="SR model file. Empty: the preferences' default model, else the shipped one")
    field: EnumProperty(
        name="SR mode", default="displacement",
        items=(("displacement", "Displacement", "Root-frame offsets added to each strand's rest shape"),
               ("rotation", "Rotation", "Per-segment rotations from rest (an SR model works with the mode it "
                                        "was trained on)")))
    groom_role: EnumProperty(
        name="Groom is", default="AUTO",
        items=(("AUTO", "Automatic", "Particle hair: guides (children are grown); Curves: dense hair"),
               ("DENSE", "Dense hair", "Guides are chosen from the groom (guide ratio)"),
               ("GUIDES", "Guides", "The groom holds the guides; dense strands are grown from them")))
    guide_ratio: FloatProperty(name="Guide ratio", default=0.1, min=0.001, max=1.0,
                               description="Guides / dense strands when guides are chosen from the groom")
    dense_count: IntProperty(name="Dense strands", default=10000, min=1, max=50000000,
                             description="Strands grown when the groom holds guides")
    samples: IntProperty(name="Points per strand", default=0, min=0, max=1024,
                         description="Resample every strand to this many points (0: keep the groom's; "
                                     "strands of different counts are resampled to 16)")
    substeps: IntProperty(name="Substeps", default=4, min=1, max=1000,
                          description="Simulator steps per frame of the full simulation (method Full simulation)")
    guide_substeps: IntProperty(name="Guide substeps", default=0, min=0, max=1000,
                                description="Simulator steps per frame of the guide simulation (0: automatic, "
                                            "hairsr picks the cheapest count that converges; a fixed count is "
                                            "cheaper, above all with deforming colliders)")
    hair_hair: BoolProperty(name="Hair-hair interaction", default=False,
                            description="Friction and repulsion between guides (slower)")
    export_guides: BoolProperty(
        name="Guides simulated in Blender", default=False,
        description="Export the hair's animated (evaluated) positions as the guide cache instead of simulating "
                    "guides in hairsr; the groom then holds the guides")
    show_guides: BoolProperty(name="Show guides", default=False,
                              description="After the bake, also import the simulated guides beside the dense hair")
    folder: StringProperty(name="Folder", subtype="DIR_PATH", default="//hairsr/",
                           description="Scene folder for the export and the cache (// is the .blend's folder)")
    hide_source: BoolProperty(name="Hide groom after bake", default=True,
                              description="After a bake, hide the source hair in the viewport and in renders "
                                          "(the baked hair takes its place)")
    fallback_radius: FloatProperty(name="Strand radius", default=0.0001, min=0.0, subtype="DISTANCE",
                                   precision=5, description="Radius of imported strands when the cache has no widths")

    # Bake on farm (hairsr farm submit; docs/farm.md).
    farm_chunk_frames: IntProperty(name="Chunk frames", default=12, min=1, max=100000,
                                   description="Frames per dense chunk (hairsr farm submit --chunk-frames)")
    farm_local: BoolProperty(name="Run here", default=True,
                             description="Run the farm plan on this machine (--local) instead of submitting it "
                                         "to Slurm")
    farm_jobs: IntProperty(name="Steps at once", default=2, min=1, max=1024,
                           description="With Run here: at most this many steps at once (-j)")
    farm_partition: StringProperty(name="Partition", default="", description="sbatch --partition (empty: none)")
    farm_account: StringProperty(name="Account", default="", description="sbatch --account (empty: none)")
    farm_time: StringProperty(name="Time limit", default="", description="sbatch --time per job, e.g. 1:00:00 "
                                                                          "(empty: none)")
    farm_mem: StringProperty(name="Memory", default="", description="sbatch --mem per job, e.g. 4G (empty: none)")
    farm_threads_per_task: IntProperty(name="Threads per task", default=0, min=0, max=1024,
                                       description="--threads-per-task (0: hairsr's default: 1 on Slurm, cores / "
                                                   "steps at once here)")
    farm_retries: IntProperty(name="Retries", default=1, min=0, max=100,
                              description="Extra attempts of a failed step (--retries)")
    farm_env_script: StringProperty(name="Environment script", subtype="FILE_PATH", default="",
                                    description="A shell file every farm job sources first (--env-script), e.g. "
                                                "module load lines")
    farm_job_root: StringProperty(name="Job folders", subtype="DIR_PATH", default="",
                                  description="Where job folders are created (on Slurm: on the shared filesystem). "
                                              "Empty: farm/ inside the scene folder")
    farm_job_dir: StringProperty(name="Job folder", subtype="DIR_PATH", default="",
                                 description="The job folder of the last farm submit")
    farm_status: StringProperty(name="Farm status", default="")

    # Bake state shown in the panel.
    bake_running: BoolProperty(default=False, options={"SKIP_SAVE"})
    bake_progress: FloatProperty(name="Progress", default=0.0, min=0.0, max=1.0, subtype="FACTOR",
                                 options={"SKIP_SAVE"})
    bake_status: StringProperty(default="", options={"SKIP_SAVE"})
    last_error: StringProperty(default="")


class HairsrCacheLink(bpy.types.PropertyGroup):
    """What an imported hair object plays back. Paths are //-relative once the .blend is saved."""
    enabled: BoolProperty(name="Play back", default=False)
    filepath: StringProperty(name="Cache", subtype="FILE_PATH", default="")
    npy_folder: StringProperty(name="NumPy export", subtype="DIR_PATH", default="")
    role: StringProperty(default="dense")
    first_frame: IntProperty(default=1)
    frames: IntProperty(default=0)
    points: IntProperty(default=0)
    error: StringProperty(default="", options={"SKIP_SAVE"})


CLASSES = (HairsrColliderItem, HairsrSettings, HairsrCacheLink)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.hairsr = PointerProperty(type=HairsrSettings)
    bpy.types.Object.hairsr_cache = PointerProperty(type=HairsrCacheLink)


def unregister():
    del bpy.types.Object.hairsr_cache
    del bpy.types.Scene.hairsr
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
