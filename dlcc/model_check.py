"""Physical sanity of a model built from a URDF: finite numbers, non-negative masses, a mass
matrix the dynamics can invert. urdfdom reports some unparsable numbers only on stderr and goes
on with NaN, and a moving joint that carries no mass makes every forward-dynamics solve singular;
both are the model file's fault and are named here, before any solve."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import InputError


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, float))) for a in arrays)


def check_model(model: pin.Model, path, planned: list[str]) -> None:
    """Raise :class:`InputError` naming the first link, joint or frame of ``model`` whose numbers
    cannot describe a robot, or the planned joints whose mass matrix is singular."""
    body = {model.joints[i].id: model.names[i] for i in range(model.njoints)}
    for i in range(1, model.njoints):
        inertia, name = model.inertias[i], body.get(i, model.names[i])
        if not _finite(inertia.mass, inertia.lever, inertia.inertia):
            raise InputError(f'"{path}": the link moved by joint "{name}" has an inertial element that is not a '
                             "finite number (mass, origin or inertia); fix its <inertial> in the URDF.")
        if inertia.mass < 0 or np.linalg.eigvalsh(inertia.inertia).min() < -1e-9 * max(1.0, abs(inertia.mass)):
            raise InputError(f'"{path}": the link moved by joint "{name}" has a negative mass or inertia '
                             f"(mass {inertia.mass:g}); give it a physical <inertial> in the URDF.")
        placement = model.jointPlacements[i]
        if not _finite(placement.translation, placement.rotation):
            raise InputError(f'"{path}": joint "{name}" has an <origin> that is not a finite number; fix it '
                             "in the URDF.")
    for frame in model.frames:
        if not _finite(frame.placement.translation, frame.placement.rotation):
            raise InputError(f'"{path}": frame "{frame.name}" has an <origin> that is not a finite number; fix '
                             "it in the URDF.")
    for what, values in (("effort", model.effortLimit), ("velocity", model.velocityLimit),
                         ("lower", model.lowerPositionLimit), ("upper", model.upperPositionLimit)):
        if np.any(np.isnan(np.asarray(values, float))):
            raise InputError(f'"{path}": a joint <limit> {what} is not a number; fix the <limit> elements in '
                             "the URDF.")
    vp = [model.joints[model.getJointId(n)].idx_v for n in planned]
    M = pin.crba(model, model.createData(), pin.neutral(model))[np.ix_(vp, vp)]
    M = 0.5 * (M + M.T)
    scale = max(float(np.abs(M).max(initial=0.0)), 1e-300)
    if not np.all(np.isfinite(M)) or np.linalg.eigvalsh(M).min() <= 1e-12 * scale:
        raise InputError(f'"{path}": the planned joints ({", ".join(planned)}) move no mass in some direction '
                         "(their mass matrix is singular), so no torque can accelerate them; give the links "
                         "they move an <inertial> with a positive mass.")
