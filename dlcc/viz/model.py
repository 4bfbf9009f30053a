"""The robot behind a result folder: its model file, URDF text, joint types and mesh files."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from .. import packages
from ..errors import InputError
from ..result import Result
from ..robot import render_urdf

PRISMATIC, REVOLUTE, CONTINUOUS = "prismatic", "revolute", "continuous"
SHOWN_MESHES = 3  # missing mesh files named in the note; the others are counted


def require_trajectory(result: Result, out_dir: Path, what: str) -> None:
    """Raise :class:`InputError` when the result holds no trajectory to show.

    Args:
        result: The loaded result.
        out_dir: Its folder (named in the message).
        what: What was asked for, e.g. "plot" or "animate".
    """
    if result.trajectory:
        return
    raise InputError(
        f'the result in "{out_dir}" has no trajectory to {what} (status: {result.status}). '
        f'{result.message} There is nothing to {what} until "dlcc solve" finds a trajectory.')


def model_file(result: Result, out_dir: Path) -> Path:
    """The model file a result was solved with.

    The path in result.json is as it was given to ``dlcc solve``, so a relative path is tried
    against the current folder and then against the result folder.
    """
    given = Path(result.problem.get("model", ""))
    for candidate in (given, Path(out_dir) / given):
        if candidate.is_file():
            return candidate.resolve()
    raise InputError(
        f'the model "{given}" named in "{Path(out_dir) / "result.json"}" was not found, neither '
        f'relative to the current folder "{Path.cwd()}" nor to "{out_dir}". Run from the folder '
        '"dlcc solve" ran in, or pass an absolute model path to "dlcc solve".')


def result_urdf(result: Result, out_dir: Path) -> tuple[str, Path]:
    """The URDF text of a result's robot (xacro expanded) and the folder of its model file."""
    path = model_file(result, out_dir)
    urdf = render_urdf(path, result.problem.get("xacro_args") or {})
    if result.problem.get("base", {}).get("kind", "fixed") != "fixed":  # the base rides on its virtual joints
        from ..base import add_planar_root
        from ..urdf import declare_world

        urdf = add_planar_root(declare_world(urdf), str(path))
    return urdf, path.parent


def joint_types(urdf: str) -> dict[str, str]:
    """``joint name: URDF type`` ("prismatic", "revolute", "continuous", "fixed", ...), of the robot's
    own joints (a ``<transmission>`` names its joints too, without a type)."""
    return {j.get("name"): j.get("type") for j in ET.fromstring(urdf).findall("joint")}


def guess_joint_types(names) -> dict[str, str]:
    """Joint types from names alone, for when the model file is not at hand."""
    return {n: PRISMATIC if n.startswith("track") else REVOLUTE for n in names}


def resolve_mesh(filename: str, model_dir: Path) -> Path | None:
    """Local file of a URDF mesh reference, or None when no candidate exists (see :mod:`dlcc.packages`).

    Args:
        filename: ``package://pkg/rel``, ``file:///abs``, an absolute or a relative path.
        model_dir: Folder of the model file; relative paths are relative to it.
    """
    return packages.resolve(filename, model_dir)


def absolute_meshes(urdf: str, model_dir: Path) -> tuple[str, list[str]]:
    """The URDF with every visual mesh filename made an absolute path.

    Returns:
        The rewritten URDF text and the references that were not found, each once (their visuals
        are dropped, so the rest of the robot can still be drawn).
    """
    root = ET.fromstring(urdf)
    missing: list[str] = []
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            mesh = visual.find("geometry/mesh")
            if mesh is None:
                continue
            path = resolve_mesh(mesh.get("filename", ""), model_dir)
            if path is None:
                if mesh.get("filename", "") not in missing:
                    missing.append(mesh.get("filename", ""))
                link.remove(visual)
            else:
                mesh.set("filename", str(path))
    return ET.tostring(root, encoding="unicode"), missing


def missing_meshes_message(missing: list[str], model_dir: Path) -> str:
    """One line naming the mesh files not found (the first few of many, with their count) and where
    they were looked for."""
    by_place: dict[str, list[str]] = {}
    for m in missing:
        by_place.setdefault(packages.searched(m, model_dir), []).append(m)
    left, parts = SHOWN_MESHES, []
    for place, ms in by_place.items():  # at least one of each place
        shown = ms[:max(left, 1)]
        left -= len(shown)
        more = f" and {len(ms) - len(shown)} more" if len(ms) > len(shown) else ""
        parts.append(f"{', '.join(shown)}{more} ({place})")
    what = ("1 mesh file not found, its visual" if len(missing) == 1 else
            f"{len(missing)} mesh files not found, their visuals")
    return (f"{what} left out: {'; '.join(parts)}. Install the package that holds them or add its folder to "
            "ROS_PACKAGE_PATH.")
