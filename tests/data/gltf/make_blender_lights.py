# Makes blender_lights.gltf and blender_lights.glb with Debian's Blender 3.4 (headless):
#   blender -b --factory-startup --python-exit-code 1 --python tests/data/gltf/make_blender_lights.py
# A point, a spot and a sun light on nested, rotated and scaled objects, exported by Blender's
# own glTF exporter (export_lights=True, Y-up). Beside them, blender_lights.expected.json holds
# what Blender itself says of each light: its world position and direction (matrix_world, in
# Blender's Z-up frame) and its settings, for host/io/test_gltf_io.cpp to check the reader against.
import json
import math
import os

import bpy
from mathutils import Vector

here = os.path.dirname(os.path.abspath(__file__))
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def add(obj, parent=None, location=(0, 0, 0), rotation=(0, 0, 0), scale=(1, 1, 1)):
    scene.collection.objects.link(obj)
    obj.parent = parent
    obj.location = location
    obj.rotation_euler = [math.radians(a) for a in rotation]
    obj.scale = scale
    return obj


rig = add(bpy.data.objects.new("Rig", None), location=(1, 2, 0.5), rotation=(0, 0, 30), scale=(2, 2, 2))
lamp_data = bpy.data.lights.new("Lamp", type='POINT')
lamp_data.energy = 100.0
lamp_data.color = (1.0, 0.8, 0.6)
lamp = add(bpy.data.objects.new("Lamp", lamp_data), parent=rig, location=(1, 0, 1))
arm = add(bpy.data.objects.new("Arm", None), parent=rig, location=(0, 1, 0), rotation=(45, 0, 0), scale=(1.5, 1.5, 1.5))
spot_data = bpy.data.lights.new("Spot", type='SPOT')
spot_data.energy = 250.0
spot_data.spot_size = math.radians(40)
spot_data.spot_blend = 0.25
spot = add(bpy.data.objects.new("Spot", spot_data), parent=arm, location=(0, 0, 2), rotation=(0, 20, 0))
sun_data = bpy.data.lights.new("Sun", type='SUN')
sun_data.energy = 3.0
sun_data.color = (0.9, 0.95, 1.0)
sun = add(bpy.data.objects.new("Sun", sun_data), location=(0, 0, 10), rotation=(30, 10, 0))
bpy.context.view_layer.update()

expected = []
for obj in (lamp, spot, sun):
    mw = obj.matrix_world
    d = (mw.to_3x3() @ Vector((0, 0, -1))).normalized()
    e = {"name": obj.name, "type": obj.data.type, "position": list(mw.translation), "direction": list(d),
         "energy": obj.data.energy, "color": list(obj.data.color)}
    if obj.data.type == 'SPOT':
        e["spot_size"] = obj.data.spot_size
        e["spot_blend"] = obj.data.spot_blend
    expected.append(e)
with open(os.path.join(here, "blender_lights.expected.json"), "w") as f:
    json.dump({"blender": bpy.app.version_string, "lights": expected}, f, indent=2)
    f.write("\n")

for fmt, ext in (('GLTF_EMBEDDED', 'gltf'), ('GLB', 'glb')):
    bpy.ops.export_scene.gltf(filepath=os.path.join(here, "blender_lights." + ext), export_format=fmt,
                              export_lights=True)
