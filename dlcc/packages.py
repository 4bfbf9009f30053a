"""``package://`` and relative mesh references -> files, without any environment set up.

A ROS package ``pkg`` is searched, in order, next to the model (the model's folder and its
ancestors, as a folder ``pkg`` or as the folder itself), in the installed example-robot-data
(its ``share`` folder and its ``robots`` folder), then on ``ROS_PACKAGE_PATH`` (``<root>/pkg``)
and ``AMENT_PREFIX_PATH`` (``<prefix>/share/pkg``).
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

ERD = "example-robot-data"


@functools.lru_cache(maxsize=1)
def example_robot_data_share() -> Path | None:
    """The ``share`` folder holding the installed example-robot-data, or None if not installed."""
    try:  # older releases ship a Python module that knows its own folder
        import example_robot_data

        robots = Path(example_robot_data.getModelPath("panda_description/urdf/panda.urdf"))
        if robots.name == "robots" and robots.parent.name == ERD:  # <share>/example-robot-data/robots
            return robots.parents[1]
    except Exception:
        pass
    from importlib import metadata

    try:  # the wheel installs its data under <prefix>/share/example-robot-data
        dist = metadata.distribution(ERD)
    except metadata.PackageNotFoundError:
        return None
    for f in dist.files or []:
        if f.name == "package.xml" and f.parent.name == ERD and f.parent.parent.name == "share":
            return Path(dist.locate_file(f)).resolve().parents[1]
    return None


def _env_paths(name: str) -> list[Path]:
    return [Path(p) for p in os.environ.get(name, "").split(os.pathsep) if p]


def package_dirs(pkg: str, model_dir: Path) -> list[Path]:
    """Candidate folders of ROS package ``pkg``, in search order (existing or not)."""
    model_dir = Path(model_dir)
    near = [model_dir, *model_dir.parents]
    dirs = [d / pkg for d in near] + [d for d in near if d.name == pkg]
    share = example_robot_data_share()
    if share is not None:
        dirs += [share / pkg, share / ERD / "robots" / pkg]
    dirs += [r / pkg for r in _env_paths("ROS_PACKAGE_PATH")]
    dirs += [r / pkg for r in _env_paths("ROS_PACKAGE_PATH") if r.name == pkg]
    dirs += [p / "share" / pkg for p in _env_paths("AMENT_PREFIX_PATH")]
    return list(dict.fromkeys(dirs))


def candidates(filename: str, model_dir: Path) -> list[Path]:
    """The files a mesh reference may mean, in search order.

    Args:
        filename: ``package://pkg/rel``, ``file:///abs``, an absolute or a relative path.
        model_dir: Folder of the model file; relative paths are relative to it.
    """
    from yourdfpy import filename_handler_ignore_directive, filename_handler_relative

    if filename.startswith("package://"):
        pkg = filename[len("package://"):].split("/", 1)[0]
        # yourdfpy's handler drops "package://pkg/" and joins the rest onto a package folder.
        return [Path(filename_handler_relative(filename, str(d))) for d in package_dirs(pkg, model_dir)]
    path = Path(filename_handler_ignore_directive(filename))  # file:///abs -> /abs
    return [path if path.is_absolute() else Path(model_dir) / path]


def resolve(filename: str, model_dir: Path) -> Path | None:
    """The local file of a mesh reference, or None when no candidate exists."""
    return next((c.resolve() for c in candidates(filename, model_dir) if c.is_file()), None)


def searched(filename: str, model_dir: Path) -> str:
    """Where a reference was looked for, in a few words for a message."""
    if not filename.startswith("package://"):
        return str(candidates(filename, model_dir)[0])
    pkg = filename[len("package://"):].split("/", 1)[0]
    found = [str(d) for d in package_dirs(pkg, model_dir) if d.is_dir()]
    if found:
        return "in " + ", ".join(found)
    return (f'no folder of package "{pkg}" next to the model, in example-robot-data, on ROS_PACKAGE_PATH '
            "or on AMENT_PREFIX_PATH")
