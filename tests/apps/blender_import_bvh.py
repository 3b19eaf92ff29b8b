# Imports a BVH into Blender the way a user would (File > Import > Motion Capture, default options)
# and checks it against what the C++ test expects: the armature has one bone per figure joint, the
# action spans every frame, and at the sampled frames every bone's head and world rotation (relative
# to its rest) are where the BVH puts that joint.
# Usage: blender --background --factory-startup --python blender_import_bvh.py -- FILE.bvh EXPECTED.json
# Prints "blender_import_bvh: ok ..." and exits 0, or prints what failed and exits 1.
import json
import math
import sys

import bpy
from bpy_extras.io_utils import axis_conversion
from mathutils import Matrix, Vector


def fail(msg):
    print("blender_import_bvh: " + msg, flush=True)
    sys.exit(1)


args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(args) != 2:
    fail("usage: blender --background --python blender_import_bvh.py -- FILE.bvh EXPECTED.json")
bvh_path, expected_path = args
with open(expected_path) as f:
    expected = json.load(f)

# Debian's blender 3.4 runs on Python 3.11, whose open() no longer takes the mode 'rU' that
# io_anim_bvh 3.4 opens the file with ("ValueError: invalid mode: 'rU'" for every BVH). Give the
# importer an open() that drops the 'U' (it only meant universal newlines, now the default).
import builtins
import io_anim_bvh.import_bvh as importer
importer.open = lambda file, mode='r', *a, **k: builtins.open(file, mode.replace('U', ''), *a, **k)

result = bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=1.0, frame_start=1, use_fps_scale=False,
                                 update_scene_fps=True, update_scene_duration=True, rotate_mode='NATIVE',
                                 axis_forward='-Z', axis_up='Y')
if result != {'FINISHED'}:
    fail("import_anim.bvh returned %s" % result)
armatures = [o for o in bpy.context.scene.objects if o.type == 'ARMATURE']
if len(armatures) != 1:
    fail("expected one armature, found %d" % len(armatures))
arm = armatures[0]
bones = arm.data.bones
if len(bones) != expected["joints"]:
    fail("armature has %d bones, the figure %d joints" % (len(bones), expected["joints"]))
action = arm.animation_data.action if arm.animation_data else None
if action is None:
    fail("the armature has no action")
start, end = action.frame_range
frames = int(round(end - start)) + 1
if frames != expected["frames"]:
    fail("action spans %d frames (%g..%g), the BVH has %d" % (frames, start, end, expected["frames"]))
if abs(bpy.context.scene.render.fps / bpy.context.scene.render.fps_base - expected["fps"]) > 1e-3:
    fail("scene fps %g, expected %g" % (bpy.context.scene.render.fps / bpy.context.scene.render.fps_base,
                                        expected["fps"]))

# BVH world (Y up) -> Blender world (Z up), as the importer converts it.
C = axis_conversion(from_forward='-Z', from_up='Y').to_3x3()
worst_p = 0.0
worst_r = 0.0
for sample in expected["samples"]:
    bpy.context.scene.frame_set(int(start) + sample["frame"])
    for name, p, R in zip(sample["names"], sample["positions"], sample["rotations"]):
        pb = arm.pose.bones.get(name)
        if pb is None:
            fail("no bone named %s" % name)
        head = arm.matrix_world @ pb.head
        want = C @ Vector(p)
        worst_p = max(worst_p, (head - want).length)
        # World rotation of the bone relative to its rest: the BVH joint's world rotation.
        delta = (arm.matrix_world @ pb.matrix).to_3x3() @ (arm.matrix_world @ pb.bone.matrix_local).to_3x3().inverted()
        want_r = C @ Matrix(R) @ C.inverted()
        err = (delta.inverted() @ want_r).to_quaternion()
        worst_r = max(worst_r, 2.0 * math.asin(min(1.0, Vector((err.x, err.y, err.z)).length)))
if worst_p > 1e-4:
    fail("bone heads differ from the BVH joints by up to %g m" % worst_p)
if worst_r > 1e-4:
    fail("bone rotations differ from the BVH joints by up to %g rad" % worst_r)
print("blender_import_bvh: ok %d bones, %d frames, max head error %.2e m, max rotation error %.2e rad"
      % (len(bones), frames, worst_p, worst_r), flush=True)
sys.exit(0)
