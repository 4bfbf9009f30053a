"""URDF text -> Pinocchio model: the world link, frame names, and faults named with their cause."""

from __future__ import annotations

import contextlib
import io
import logging
import os
import tempfile
import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING

from .errors import InputError

if TYPE_CHECKING:
    import pinocchio as pin

WORLD = "world"


def declare_world(urdf: str) -> str:
    """The URDF with ``<link name="world"/>`` added when a joint hangs from an undeclared world link.

    Pinocchio keeps a declared ``world`` root link as a body frame on its universe (welded); a
    ``world`` that joints name but no ``<link>`` declares (common in arm descriptions meant to be
    attached to something) makes urdfdom refuse the whole file. Declared, it is the universe.
    """
    root = ET.fromstring(urdf)
    links = {link.get("name") for link in root.iter("link")}
    parents = {p.get("link") for p in root.findall("joint/parent")}
    if WORLD in links or WORLD not in parents:
        return urdf
    root.insert(0, ET.Element("link", name=WORLD))
    return ET.tostring(root, encoding="unicode")


def tree_faults(urdf: str) -> list[str]:
    """What makes a URDF's links and joints not a tree, in words (empty when it is one)."""
    root = ET.fromstring(urdf)
    faults, links, children = [], [], {}
    for link in root.findall("link"):
        name = link.get("name")
        if name in links:
            faults.append(f'link "{name}" is declared twice')
        links.append(name)
    for joint in root.findall("joint"):
        name = joint.get("name")
        parent, child = joint.find("parent"), joint.find("child")
        for tag, end in (("parent", parent), ("child", child)):
            if end is None or not end.get("link"):
                faults.append(f'joint "{name}" has no <{tag} link="..."/>')
            elif end.get("link") not in links:
                faults.append(f'joint "{name}" names {tag} link "{end.get("link")}", which no <link> declares')
        if child is not None and child.get("link"):
            if child.get("link") in children:
                faults.append(f'link "{child.get("link")}" is the child of two joints '
                              f'("{children[child.get("link")]}" and "{name}")')
            children[child.get("link")] = name
    roots = [n for n in links if n not in children]
    if len(links) > 0 and len(roots) != 1 and not faults:
        faults.append(f"{len(roots)} root links ({', '.join(roots) or 'none: the joints form a loop'}); "
                      "a URDF needs exactly one")
    return faults


def limit_faults(urdf: str) -> list[str]:
    """The joints whose ``<limit>`` urdfdom refuses, by name: missing on a revolute or prismatic joint,
    or without its effort or velocity (urdfdom's own words name neither the joint nor the fix)."""
    faults = []
    for joint in urdf_joints(ET.fromstring(urdf)):
        name, kind, limit = joint.get("name"), joint.get("type"), joint.find("limit")
        if limit is None:
            if kind in ("revolute", "prismatic"):
                faults.append(f'{kind} joint "{name}" has no <limit>: give it <limit lower="..." upper="..." '
                              'effort="..." velocity="..."/>')
            continue
        missing = [a for a in ("effort", "velocity") if limit.get(a) is None]
        if missing:
            faults.append(f'the <limit> of joint "{name}" has no {" and no ".join(missing)} attribute, which '
                          f'urdfdom requires (dlcc reads the effort as K1 and effort/velocity as K2; a task '
                          f'can override them under actuators, but the attributes must be there)')
    return faults


def urdf_joints(root: ET.Element) -> list[ET.Element]:
    """The robot's own joints: the top-level ``<joint>`` elements (a ``<transmission>`` names joints too)."""
    return root.findall("joint")


def attribute_faults(urdf: str) -> list[str]:
    """yourdfpy's validation of a URDF's elements and attributes (missing names, types, limits)."""
    import yourdfpy

    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    try:
        robot = yourdfpy.URDF.load(io.StringIO(urdf), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy fails on some faults (e.g. a joint without child) with no message
        return [f"yourdfpy cannot read it ({type(exc).__name__}: {exc})"]
    robot.validate()
    return [str(e).removeprefix(f"{type(e).__name__}: ").rstrip(".") for e in robot.errors]


@contextlib.contextmanager
def _stderr_captured(sink: list[str]):
    """Collect what C++ code writes on file descriptor 2 (urdfdom prints its reasons there)."""
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = os.dup(2)
        os.dup2(tmp.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.append(tmp.read().decode(errors="replace"))


def build_model(urdf: str, where: str) -> pin.Model:
    """Pinocchio model of a URDF text; a file urdfdom refuses is named with the reason.

    Args:
        urdf: URDF text, as :func:`declare_world` returns it.
        where: The model file, for messages.
    """
    import pinocchio as pin

    captured: list[str] = []
    try:
        with _stderr_captured(captured):
            return pin.buildModelFromXML(urdf)
    except Exception as exc:
        causes = tree_faults(urdf) or limit_faults(urdf) or attribute_faults(urdf)
        if not causes:  # urdfdom's own words: "Error: <reason>\n at line ... in model.cpp"
            lines = [s.strip() for s in "".join(captured).splitlines()]
            causes = [s.removeprefix("Error:").strip() for s in lines if s.startswith("Error:")] or [str(exc)]
        raise InputError(f'"{where}" is not a URDF Pinocchio can build: {"; ".join(causes)}. Fix the URDF '
                         "file accordingly.") from None


SHARED = "#joint"  # marks, during a reduction, a joint whose name a link or another frame also carries


def reduced_model(full: pin.Model, lock_ids: list[int], q_ref) -> pin.Model:
    """``pin.buildReducedModel(full, lock_ids, q_ref)`` for a model where a joint and a link share a name.

    The reduction looks frames up by name and refuses a name two frames carry ("Several frames match
    the filter": example-robot-data's SO-100 names a joint and a link "gripper"); such joints are
    renamed on a copy while it runs, and their names given back in the reduced model.
    """
    import pinocchio as pin

    others = {f.name for f in full.frames if f.type != pin.FrameType.JOINT}
    shared = [j for j in range(1, full.njoints) if full.names[j] in others]
    if not shared:
        return pin.buildReducedModel(full, lock_ids, q_ref)
    model = pin.Model(full)
    marked = set()
    for j in shared:
        marked.add(model.names[j])
        model.names[j] = model.names[j] + SHARED
    _rename_frames(model, lambda f: f.type == pin.FrameType.JOINT and f.name in marked, lambda n: n + SHARED)
    reduced = pin.buildReducedModel(model, lock_ids, q_ref)
    for j in range(reduced.njoints):
        reduced.names[j] = reduced.names[j].removesuffix(SHARED)
    _rename_frames(reduced, lambda f: f.name.endswith(SHARED), lambda n: n.removesuffix(SHARED))
    return reduced


def _rename_frames(model: pin.Model, which, renamed) -> None:
    for i in range(len(model.frames)):
        frame = model.frames[i]
        if which(frame):
            frame.name = renamed(frame.name)
            model.frames[i] = frame


# Frame types in the order a name shared by several frames is read: a link first.
def frame_id(model: pin.Model, name: str) -> int:
    """Id of the frame ``name``, the link's when a joint and a link share the name.

    Pinocchio's ``getFrameId(name)`` refuses a name several frames carry ("Several frames match
    the filter"); URDFs often name a joint and its child link alike.
    """
    import pinocchio as pin

    order = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT, pin.FrameType.JOINT,
             pin.FrameType.SENSOR)
    ids = {model.frames[i].type: i for i in range(len(model.frames)) if model.frames[i].name == name}
    for kind in order:
        if kind in ids:
            return ids[kind]
    raise KeyError(name)
