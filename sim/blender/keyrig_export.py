"""Blender add-on: export the active object's action as a keyrig show (JSON).

Install: Edit > Preferences > Add-ons > Install… > sim/blender/keyrig_export.py, then
File > Export > keyrig show (.json). From a script or the command line:

    blender -b scene.blend --python-expr "import keyrig_export; keyrig_export.export_active('show.json')"

(with sim/blender on Blender's Python path, e.g. PYTHONPATH=sim/blender).

Each F-curve becomes a scalar channel, in the F-curve's own units (rotations in radians):
``location.x``, ``rotation_euler.z``, ``rotation_quaternion.w``, ``scale.y``, a custom property
``["jaw"]`` as ``jaw``; other paths as ``path[index]``. Times are seconds from the scene's start
frame (frame_start ↦ 0) at the scene's frame rate — or from the earliest key, when a key comes before
the start frame (keyrig's show time starts at 0; the description says which frame that is). Each key keeps Blender's exact handles
(absolute points, converted to keyrig's relative (seconds, value) handles; keyrig shortens
overreaching handles the way Blender does when it evaluates), its interpolation (CONSTANT → step,
LINEAR → linear, BEZIER → bezier, the easing modes → ease with Blender's type, direction,
back, and for ELASTIC Blender's own style with amplitude and period made relative to the segment) and the curve's extrapolation (LINEAR → "extrapolate": "linear").
A quaternion rotation also becomes a quat channel ``orientation`` made of its four component
channels, normalised per sample as Blender does (for a pan-tilt output in the rig).
"""

import json
import os
import math

bl_info = {
    "name": "keyrig show export",
    "author": "keyrig",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Export > keyrig show (.json)",
    "description": "Export the active object's action as a keyrig show",
    "category": "Import-Export",
}

EASINGS = {"SINE": "sine", "QUAD": "quad", "CUBIC": "cubic", "QUART": "quart", "QUINT": "quint", "EXPO": "expo",
           "CIRC": "circ", "BACK": "back", "BOUNCE": "bounce", "ELASTIC": "elastic"}
AXES = "xyz"
# keyrig's bounds on an ease's back, amplitude (× the change) and |period| (× the segment), and
# the shortest |period| (formats/show/show_loader.cpp).
EASE_PARAMETER_LIMIT = 1e6
MIN_EASE_PERIOD = 2e-4
QUAT_AXES = "wxyz"


class ExportError(Exception):
    pass


def channel_name(fcurve):
    path, index = fcurve.data_path, fcurve.array_index
    if path.startswith('["') and path.endswith('"]'):
        return path[2:-2]
    if path == "rotation_quaternion":
        return f"{path}.{QUAT_AXES[index]}"
    if path in ("location", "rotation_euler", "scale", "delta_location", "delta_rotation_euler", "delta_scale"):
        return f"{path}.{AXES[index]}"
    return f"{path}[{index}]"


def easing_mode(kp):
    # Blender's AUTO: ease out for the "dynamic" effects, ease in for the rest.
    if kp.easing == "AUTO":
        return "out" if kp.interpolation in ("BACK", "BOUNCE", "ELASTIC") else "in"
    return {"EASE_IN": "in", "EASE_OUT": "out", "EASE_IN_OUT": "in_out"}[kp.easing]


def export_fcurve(fcurve, fps, origin):
    """One F-curve as a keyrig scalar channel (a dict ready for JSON)."""
    if len(fcurve.modifiers) > 0:
        raise ExportError(f"{fcurve.data_path}[{fcurve.array_index}]: F-curve modifiers are not supported")
    points = list(fcurve.keyframe_points)
    if not points:
        raise ExportError(f"{fcurve.data_path}[{fcurve.array_index}]: no keyframes")
    keys = []
    for kp in points:
        frame, value = kp.co
        key = {"t": (frame - origin) / fps, "v": value,
               # Blender's handles are absolute points; keyrig's are relative to the key.
               "in": [(kp.handle_left[0] - frame) / fps, kp.handle_left[1] - value],
               "out": [(kp.handle_right[0] - frame) / fps, kp.handle_right[1] - value]}
        if kp.interpolation == "CONSTANT":
            key["interp"] = "step"
        elif kp.interpolation == "LINEAR":
            key["interp"] = "linear"
        elif kp.interpolation == "BEZIER":
            key["interp"] = "bezier"
        else:
            key["interp"] = "ease"
            ease = {"type": EASINGS[kp.interpolation], "mode": easing_mode(kp)}
            where = f"{channel_name(fcurve)}: the {kp.interpolation} key at frame {kp.co[0]:g}"
            if kp.interpolation == "BACK":
                if abs(kp.back) > EASE_PARAMETER_LIMIT:
                    raise ExportError(f"{where}: its back {kp.back:g} is beyond keyrig's ±{EASE_PARAMETER_LIMIT:g}")
                ease["back"] = kp.back
            if kp.interpolation == "ELASTIC":
                # Blender's amplitude is in value units and its period in frames: keyrig's are
                # relative to the segment (its change and its length).
                index = points.index(kp)
                if index + 1 < len(points):
                    nxt = points[index + 1]
                    change = nxt.co[1] - value
                    length = nxt.co[0] - frame
                    relative = kp.amplitude / abs(change) if change else 0.0
                    # Blender's default for a zero period: 0.3 of the segment (0.45 for in_out).
                    # Any other period, negative too, is used as it is.
                    default = 0.45 if ease["mode"] == "in_out" else 0.3
                    period = (kp.period if kp.period != 0 else default * length) / length
                    if not MIN_EASE_PERIOD <= abs(period) <= EASE_PARAMETER_LIMIT:
                        raise ExportError(f"{where}: its period is {period:.3g} of the segment (keyrig allows "
                                          f"{MIN_EASE_PERIOD:g} … {EASE_PARAMETER_LIMIT:g} either way)")
                    if change == 0 or relative > EASE_PARAMETER_LIMIT:
                        # No change to be relative to (or one under a millionth of the swing):
                        # Blender's amplitude as it is, in value units (the curve swings about
                        # the key and comes back to it).
                        ease.update({"style": "blender", "swing": kp.amplitude, "period": period})
                    else:
                        ease.update({"style": "blender", "amplitude": relative, "period": period})
            key["ease"] = ease
        keys.append(key)
    channel = {"name": channel_name(fcurve), "type": "scalar", "interp": keys[0]["interp"], "keys": keys}
    if fcurve.extrapolation == "LINEAR":
        channel["extrapolate"] = "linear"
    return channel


def show_origin(action, scene):
    """The frame keyrig's show time 0 stands for: the scene's start frame, or the earliest key
    when one comes before it (Blender's start frame cannot go below 0; keys can)."""
    earliest = min((kp.co[0] for fc in action.fcurves for kp in fc.keyframe_points), default=scene.frame_start)
    return min(scene.frame_start, earliest)


def export_sound(scene, origin):
    """The scene's sound strip as the show's audio ({"file": absolute path, "offset": s}), or None.
    keyrig plays one file whole from its first sample, at the offset: a trimmed, retimed or
    second sound strip is refused rather than exported as a different sound."""
    editor = scene.sequence_editor
    if editor is None:
        return None
    sounds = [s for s in editor.sequences_all if s.type == "SOUND" and not s.mute]
    if not sounds:
        return None
    if len(sounds) > 1:
        raise ExportError("%d sound strips (%s): keyrig plays one; mute the others" %
                          (len(sounds), ", ".join(s.name for s in sounds)))
    strip = sounds[0]
    where = "sound strip %s" % strip.name
    if strip.frame_offset_start != 0 or strip.frame_offset_end != 0:
        raise ExportError(where + " is trimmed: keyrig plays the file whole; trim the file instead")
    if abs(getattr(strip, "pitch", 1.0) - 1.0) > 1e-9 or abs(getattr(strip, "speed_factor", 1.0) - 1.0) > 1e-9:
        raise ExportError(where + " is played faster or slower: keyrig plays sound at its own speed")
    import bpy
    fps = scene.render.fps / scene.render.fps_base
    # Its first sample plays at the strip's start frame; show time 0 is the origin frame.
    return {"file": bpy.path.abspath(strip.sound.filepath), "offset": (strip.frame_start - origin) / fps}


def export_action(obj, scene):
    if obj is None or obj.animation_data is None or obj.animation_data.action is None:
        raise ExportError("the active object has no action to export")
    fps = scene.render.fps / scene.render.fps_base
    action = obj.animation_data.action
    origin = show_origin(action, scene)
    channels = [export_fcurve(fc, fps, origin) for fc in action.fcurves]
    # A quaternion rotation: its four component curves (w, x, y, z in a row), then the
    # orientation keyrig samples from them — each component on its own curve, normalised, which
    # is what Blender shows (it does not slerp).
    quaternion = [c for c in channels if c["name"].startswith("rotation_quaternion.")]
    if quaternion:
        if len(quaternion) != 4:
            raise ExportError("rotation_quaternion needs all four components keyed (w, x, y, z)")
        quaternion.sort(key=lambda c: QUAT_AXES.index(c["name"][-1]))
        channels = [c for c in channels if c not in quaternion] + quaternion
        channels.append({"name": "orientation", "type": "quat", "components": [c["name"] for c in quaternion],
                         "description": "rotation_quaternion as Blender evaluates it: per component, normalised"})
    names = [c["name"] for c in channels]
    if len(set(names)) != len(names):
        raise ExportError("two F-curves map to the same channel name")
    show = {"keyrig": 1, "name": action.name,
            "description": f"exported from Blender {obj.name} at {fps:g} fps, show time 0 at frame {origin:g}"}
    audio = export_sound(scene, origin)
    if audio is not None:
        show["audio"] = audio
    show["channels"] = channels
    return show


def export_active(path):
    import bpy
    show = export_action(bpy.context.view_layer.objects.active, bpy.context.scene)
    if "audio" in show:  # as the show file finds it: relative to the show's folder
        show["audio"]["file"] = os.path.relpath(show["audio"]["file"], os.path.dirname(os.path.abspath(path)))
    with open(path, "w", encoding="utf-8") as f:
        json.dump(show, f, indent=1)
    return show


try:
    import bpy
    from bpy_extras.io_utils import ExportHelper

    class EXPORT_OT_keyrig_show(bpy.types.Operator, ExportHelper):
        """Export the active object's action as a keyrig show"""
        bl_idname = "export_anim.keyrig_show"
        bl_label = "Export keyrig show"
        filename_ext = ".json"

        def execute(self, context):
            try:
                export_active(self.filepath)
            except ExportError as e:
                self.report({"ERROR"}, str(e))
                return {"CANCELLED"}
            return {"FINISHED"}

    def menu_func(self, context):
        self.layout.operator(EXPORT_OT_keyrig_show.bl_idname, text="keyrig show (.json)")

    def register():
        bpy.utils.register_class(EXPORT_OT_keyrig_show)
        bpy.types.TOPBAR_MT_file_export.append(menu_func)

    def unregister():
        bpy.types.TOPBAR_MT_file_export.remove(menu_func)
        bpy.utils.unregister_class(EXPORT_OT_keyrig_show)
except ImportError:  # outside Blender: the module still imports, for tests of its pure parts
    pass
