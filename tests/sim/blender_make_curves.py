"""Run inside Blender (blender -b --factory-startup --python blender_make_curves.py -- OUT_DIR).

Builds an object whose action has F-curves of every handle type and interpolation keyrig's
exporter handles, exports it with sim/blender/keyrig_export.py to OUT_DIR/show.json, and writes
Blender's own evaluation, fcurve.evaluate(frame), at many frames (before, between and after the
keys) to OUT_DIR/expected.json — the reference the round-trip test compares keyrig with.
"""
import json
import os
import sys

import bpy

out_dir = sys.argv[sys.argv.index("--") + 1]
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "sim", "blender"))
import keyrig_export  # noqa: E402

scene = bpy.context.scene
scene.render.fps = 25  # a frame is 40 ms: every tested time is exact in keyrig's µs
scene.render.fps_base = 1.0
scene.frame_start = 1
obj = bpy.data.objects.new("rig", None)
scene.collection.objects.link(obj)
bpy.context.view_layer.objects.active = obj


def keyed(path, index, frames_values):
    """Keys (frame, value) on path[index]; returns the F-curve."""
    for frame, value in frames_values:
        if path.startswith('["'):
            obj[path[2:-2]] = value
            obj.keyframe_insert(path, frame=frame)
        else:
            getattr(obj, path)[index] = value
            obj.keyframe_insert(path, index=index, frame=frame)
    action = obj.animation_data.action
    return next(fc for fc in action.fcurves if fc.data_path == path and fc.array_index == index)


wave = [(1, 0.0), (13, 10.0), (20, -4.0), (34, 6.0), (49, 6.5)]
# Bézier with each handle type (the auto types are computed by Blender; keyrig gets the points).
for name, handle in [("auto", "AUTO"), ("auto_clamped", "AUTO_CLAMPED"), ("vector", "VECTOR")]:
    obj[name] = 0.0
    fc = keyed(f'["{name}"]', 0, wave)
    for kp in fc.keyframe_points:
        kp.handle_left_type = kp.handle_right_type = handle
    fc.update()
# Free and aligned handles, some reaching past the neighbouring key (Blender shortens them).
obj["free"] = 0.0
fc = keyed('["free"]', 0, wave)
for i, kp in enumerate(fc.keyframe_points):
    kp.handle_left_type = kp.handle_right_type = "FREE"
    x, y = kp.co
    kp.handle_left = (x - 3 - 6 * (i % 2), y + 4 - i)
    kp.handle_right = (x + 9 + 5 * (i % 3), y - 3 + 2 * i)
obj["aligned"] = 0.0
fc = keyed('["aligned"]', 0, wave)
for i, kp in enumerate(fc.keyframe_points):
    kp.handle_left_type = kp.handle_right_type = "ALIGNED"
    x, y = kp.co
    kp.handle_left = (x - 4, y - 2 + i)
    kp.handle_right = (x + 14, y + (2 - i) * 3.5)
# Constant and linear.
for name, ipo in [("constant", "CONSTANT"), ("linear", "LINEAR")]:
    obj[name] = 0.0
    fc = keyed(f'["{name}"]', 0, wave)
    for kp in fc.keyframe_points:
        kp.interpolation = ipo
# Every easing type in every direction (segments alternate the directions).
for ipo in ["SINE", "QUAD", "CUBIC", "QUART", "QUINT", "EXPO", "CIRC", "BOUNCE", "BACK", "ELASTIC"]:
    name = "ease_" + ipo.lower()
    obj[name] = 0.0
    fc = keyed(f'["{name}"]', 0, wave)
    for i, kp in enumerate(fc.keyframe_points):
        kp.interpolation = ipo
        kp.easing = ["EASE_IN", "EASE_OUT", "EASE_IN_OUT", "AUTO", "EASE_IN"][i]
        if ipo == "BACK":
            kp.back = 1.2 + 0.4 * i
        if ipo == "ELASTIC":  # below and above the change, default and explicit periods
            # changes 10, −14, 10, 0.5: amplitudes below the change (blended), above it on a
            # falling and on a rising segment, and zero
            kp.amplitude = [0.8, 20.0, 15.0, 0.0, 2.0][i]
            kp.period = [4.1, 3.0, 2.0, 6.0, 5.0][i]
# Blender's wider easing ranges (the exporter once refused them): overshoots beyond 3 and
# negative, amplitudes many times the change, negative and long periods, the default period.
wide = wave + [(60, 2.0), (72, 2.0), (80, 1.0)]  # changes 10, −14, 10, 0.5, −4.5, 0 (a hold), −1
obj["ease_back_wide"] = 0.0
fc = keyed('["ease_back_wide"]', 0, wide)
for i, kp in enumerate(fc.keyframe_points):
    kp.interpolation = "BACK"
    kp.easing = ["EASE_IN", "EASE_OUT", "EASE_IN_OUT", "EASE_IN", "EASE_IN_OUT", "AUTO", "EASE_IN", "AUTO"][i]
    kp.back = [3.5, -2.0, 8.0, 25.0, -0.5, 1.0, 4.0, 1.0][i]
obj["ease_elastic_wide"] = 0.0
fc = keyed('["ease_elastic_wide"]', 0, wide)
for i, kp in enumerate(fc.keyframe_points):
    kp.interpolation = "ELASTIC"
    kp.easing = ["EASE_OUT", "EASE_IN", "EASE_IN_OUT", "EASE_OUT", "EASE_IN_OUT", "AUTO", "EASE_IN_OUT", "AUTO"][i]
    # 40× the change with a negative period; 5× with a period 6× the segment; 0.2× (blended)
    # with a negative period; 60× with the default period; 22× with a long negative one; a
    # swing of 3 about a held value (no change to be relative to).
    kp.amplitude = [400.0, 70.0, 2.0, 30.0, 100.0, 3.0, 0.0, 0.0][i]
    kp.period = [-3.0, 40.0, -2.5, 0.0, -60.0, 2.0, 0.0, 0.0][i]
# Location with linear extrapolation: a Bézier end, a linear end; Euler rotation (radians).
fc = keyed("location", 0, [(1, 0.0), (10, 2.0), (30, -1.0)])
fc.extrapolation = "LINEAR"
fc.keyframe_points[0].handle_left_type = "FREE"
fc.keyframe_points[0].handle_left = (-4, -1.5)
fc.keyframe_points[2].interpolation = "LINEAR"
fc.keyframe_points[1].interpolation = "LINEAR"
fc = keyed("location", 1, [(1, 1.0), (25, 3.0)])
fc.extrapolation = "LINEAR"
for kp in fc.keyframe_points:
    kp.interpolation = "LINEAR"
keyed("rotation_euler", 2, [(1, 0.0), (15, 1.2), (40, -0.4)])
# A lone BEZIER key with sloped handles and linear extrapolation: Blender goes on along the
# handles on both sides.
obj["single"] = 0.0
fc = keyed('["single"]', 0, [(20, 3.0)])
fc.extrapolation = "LINEAR"
kp = fc.keyframe_points[0]
kp.handle_left_type = kp.handle_right_type = "FREE"
kp.handle_left, kp.handle_right = (14, 1.0), (23, 7.5)
# A key before the scene's start frame (frame −5 < frame_start 1): the show's time starts there.
obj["early"] = 0.0
fc = keyed('["early"]', 0, [(-5, 2.0), (6, -1.0), (18, 4.0)])
# keyrig's own automatic handles against Blender's, AUTO and AUTO_CLAMPED, each with constant and
# linear extrapolation: uneven intervals from 1:10 to 10:1 (Blender limits a handle's reach to 5×
# the other side's interval), extremes, a plateau and both end keys.
auto_keys = [(1, 0.0), (2, 5.0), (12, 2.0), (14, 2.0), (34, 8.0), (36, -3.0), (37, -2.5), (47, 4.0), (50, 4.0),
             (51, 1.0)]
auto_channels = []
for handle in ("AUTO", "AUTO_CLAMPED"):
    for extrapolation in ("CONSTANT", "LINEAR"):
        name = f"keyrig_{handle.lower()}_{extrapolation.lower()}"
        obj[name] = 0.0
        fc = keyed(f'["{name}"]', 0, auto_keys)
        fc.auto_smoothing = "NONE"  # classic handles (Blender 3.4's factory default is continuous acceleration)
        for kp in fc.keyframe_points:
            kp.handle_left_type = kp.handle_right_type = handle
        fc.extrapolation = extrapolation
        fc.update()
        auto_channels.append({"name": name + "_own", "type": "scalar", "interp": "bezier", "handles": handle.lower(),
                              "extrapolate": extrapolation.lower(), "keys": [{"t": f, "v": v} for f, v in auto_keys]})
# Quaternion rotation: Blender keys and evaluates each component on its own.
obj.rotation_mode = "QUATERNION"
for frame, q in [(1, (1, 0, 0, 0)), (18, (0.8, 0.2, -0.3, 0.47)), (44, (0.2, -0.6, 0.5, 0.59))]:
    obj.rotation_quaternion = q
    obj.keyframe_insert("rotation_quaternion", frame=frame)

# The scene's soundtrack: a sound strip starting at frame 13 (0.48 s into the scene), a WAV made
# here by Python's wave module.
import math, struct, wave
voice = os.path.join(out_dir, "voice.wav")
with wave.open(voice, "wb") as w:
    w.setnchannels(1)
    w.setsampwidth(2)
    w.setframerate(22050)
    w.writeframes(b"".join(struct.pack("<h", int(8000 * math.sin(i / 7))) for i in range(22050)))
scene.sequence_editor_create()
scene.sequence_editor.sequences.new_sound("voice", voice, 1, 13)

show = keyrig_export.export_active(os.path.join(out_dir, "show.json"))
# Show time 0: the earliest key (frame −5, before the start frame), worked out here on its own.
origin = min([scene.frame_start] + [kp.co[0] for fc in obj.animation_data.action.fcurves for kp in fc.keyframe_points])
# keyrig's automatic handles: the same keys without handles, times in seconds from the origin.
for ch in auto_channels:
    for k in ch["keys"]:
        k["t"] = (k["t"] - origin) / 25
with open(os.path.join(out_dir, "auto.json"), "w") as f:
    json.dump({"keyrig": 1, "name": "automatic handles", "channels": auto_channels}, f)
frames = [1 - 10 + 0.25 * i for i in range(4 * 95)]  # frames −9 … 85.75
expected = {"fps": 25, "frame_start": 1, "origin": origin, "frames": frames, "curves": {}}
for fc in obj.animation_data.action.fcurves:
    expected["curves"][keyrig_export.channel_name(fc)] = [fc.evaluate(f) for f in frames]
for ch in auto_channels:  # keyrig's own handles, held to the same Blender curve
    expected["curves"][ch["name"]] = expected["curves"][ch["name"][:-len("_own")]]
with open(os.path.join(out_dir, "expected.json"), "w") as f:
    json.dump(expected, f)
print("keyrig-blender: exported", len(show["channels"]), "channels;", len(frames), "frames evaluated")

# What keyrig cannot reproduce yet is refused, not exported as a different curve.
other = bpy.data.objects.new("elastic", None)
scene.collection.objects.link(other)
other["e"] = 0.0
other.keyframe_insert('["e"]', frame=1)
other["e"] = 1.0
other.keyframe_insert('["e"]', frame=20)
other.animation_data.action.fcurves[0].modifiers.new("CYCLES")
try:
    keyrig_export.export_action(other, scene)
    print("keyrig-blender: a modifier was exported")
except keyrig_export.ExportError as e:
    print("keyrig-blender: refused:", e)
