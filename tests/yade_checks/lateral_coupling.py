"""YADE check: the law adapter's lateral-extension coupling in a random packing.

    yade -n -x tests/yade_checks/lateral_coupling.py CASE.toml OUT.json

Equilibrates the case's packing (Tatara + lateral extension) at 1 MPa, then records:
(1) the largest difference between the contact normals the adapter derives from the body positions and
    YADE's own ScGeom normals (sign-free: |n_a x n_g|), and between the lateral-extension offsets built from
    each set of normals, relative to the largest offset;
(2) after one more law update, how far the forces YADE now carries, kno u^1.5 - adhesionForce, are from the
    coupled law's fixed point F = F_law(u + L(F)), evaluated independently with analysis.contact, and how far
    the tangent they carry until the next update is from the one numerics.lateral_extension_tangent asks for;
(3) after each of the next numerics.light_contact_period steps (the light-contact hook, a PyRunner whose iterPeriod
    is recorded, re-imposes the contacts with L > numerics.light_contact_ratio u once in them; every step at the
    default period 1), how far the light contacts' kno u^1.5 - adhesionForce at their new overlap is from
    F_law(u + L), L from the forces YADE carries at every contact after that step (analysis.contact, ScGeom
    normals): the largest over the steps, so a longer period shows the drift between the hook's runs.
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[2]))  # YADE's execfile: the repo without PYTHONPATH

import numpy as np  # noqa: E402
from yade import O, Vector3  # noqa: E402

from analysis.cases import load_case  # noqa: E402
from analysis.contact import lateral_extension  # noqa: E402
from yade_scripts import loading  # noqa: E402
from yade_scripts.build import build_scene  # noqa: E402
from yade_scripts.launcher import run_main  # noqa: E402


def geometric_normals(adapter) -> np.ndarray:
    return np.array([[float(c) for c in interaction.geom.normal] for interaction in adapter.governed_interactions()])


def light_contact_hook_period() -> int:
    """The iterPeriod of the scene's light-contact hook (yade_scripts.scene.light_contact_hooks), 0 without one."""
    return next((int(engine.iterPeriod) for engine in O.engines if engine.label == "light_contact_hook"), 0)


def light_contact_errors(adapter) -> np.ndarray:
    """Each remembered light contact's carried force kno u^1.5 - adhesionForce against F_law(u + L) now, relative, L
    from the forces YADE carries at every contact (ScGeom normals)."""
    remembered = adapter.light_contacts
    interactions = adapter.governed_interactions()
    forces = np.array([float(i.phys.normalForce.norm()) for i in interactions])
    ids = np.array([(i.id1, i.id2) for i in interactions])
    swap = adapter.is_wall[ids[:, 0]]
    body1, body2 = np.where(swap, ids[:, 1], ids[:, 0]), np.where(swap, ids[:, 0], ids[:, 1])
    offsets = lateral_extension.contact_offsets(body1, body2, geometric_normals(adapter), forces,
                                                adapter.radius_by_body, adapter.deformable_by_body,
                                                adapter.law.young_pa, adapter.law.poisson)
    position = {(int(a), int(b)): k for k, (a, b) in enumerate(zip(body1, body2))}
    carried, expected = [], []
    for interaction in remembered.interactions:
        first, second = (interaction.id2, interaction.id1) if adapter.is_wall[interaction.id1] else \
            (interaction.id1, interaction.id2)
        radius = adapter.radius_by_body[first]
        partner = np.inf if adapter.is_wall[second] else adapter.radius_by_body[second]
        overlap = float(interaction.geom.penetrationDepth)
        if not interaction.isReal or overlap <= 0:
            continue
        carried.append(float(interaction.phys.kno) * overlap ** 1.5 - float(interaction.phys.adhesionForce))
        law_overlap = overlap + offsets[position[(int(first), int(second))]]
        expected.append(float(adapter.law.normal_force(law_overlap, radius, partner)))
    return np.abs(np.array(carried) / np.array(expected) - 1.0)


def light_contact_check(adapter) -> dict:
    """(3) of the module docstring: the light contacts against the coupled law after each step of one hook period
    following an update."""
    remembered = adapter.light_contacts
    ratio_at_update = remembered.offsets_m / np.array([float(i.geom.penetrationDepth) for i in remembered.interactions])
    # move the grains of the light contacts by 2 % of their overlap, so the step changes their law forces (unhooked,
    # their constants would then be off the law by ~3 % of the force)
    for interaction in remembered.interactions:
        grain = O.bodies[interaction.id2 if adapter.is_wall[interaction.id1] else interaction.id1]
        grain.state.pos = grain.state.pos + Vector3(0.02 * float(interaction.geom.penetrationDepth), 0.0, 0.0)
    period = light_contact_hook_period()
    worst = []
    for _ in range(max(period, 1)):
        O.step()  # the InteractionLoop, then (once in the period) the light-contact hook at this step's overlaps
        worst.append(float(np.max(light_contact_errors(adapter))))
    return {"light_contacts": int(len(remembered.interactions)), "light_ratio": adapter.light_contact_ratio,
            "light_period": period, "light_offset_to_overlap_min": float(np.min(ratio_at_update)),
            "light_rel_diff_max": max(worst), "light_rel_diff_by_step": worst}


def main(argv: list[str]) -> int:
    case_file, out_file = argv
    run = load_case(case_file)[0]
    scene = build_scene(run)
    loading.equilibrate(scene, 1.0e6)
    adapter = scene.adapter
    contacts = adapter.gather()
    from_positions = adapter.contact_normals(contacts.body1, contacts.body2)
    from_positions /= np.linalg.norm(from_positions, axis=1, keepdims=True)
    from_geometry = geometric_normals(adapter)
    angle = float(np.max(np.linalg.norm(np.cross(from_positions, from_geometry), axis=1)))
    offsets = contacts.coupling.offsets(contacts.yade_force_n)
    reference = lateral_extension.contact_offsets(contacts.body1, contacts.body2, from_geometry, contacts.yade_force_n,
                                                  adapter.radius_by_body, adapter.deformable_by_body,
                                                  adapter.law.young_pa, adapter.law.poisson)
    adapter.update()
    physics = [interaction.phys for interaction in adapter.governed_interactions()]
    carried = np.array([float(p.kno) * max(u, 0.0) ** 1.5 - float(p.adhesionForce)
                        for p, u in zip(physics, contacts.overlap_m)])
    law_overlap = contacts.overlap_m + lateral_extension.contact_offsets(
        contacts.body1, contacts.body2, from_geometry, carried, adapter.radius_by_body, adapter.deformable_by_body,
        adapter.law.young_pa, adapter.law.poisson)
    law_force = np.where(contacts.overlap_m > 0, adapter.law.normal_force(law_overlap, contacts.radius_m,
                                                                         contacts.partner_radius_m), 0.0)
    loaded = law_force > 0
    # the tangent YADE's Mindlin law carries until the next update, d(kno u^1.5 - a)/du = 1.5 kno sqrt(u), against
    # the one the case asks for (pair law, or coupled under proportional loading), where the offset a is not capped
    kno = np.array([float(p.kno) for p in physics])
    adhesion = np.array([float(p.adhesionForce) for p in physics])
    carried_tangent = 1.5 * kno * np.sqrt(np.clip(contacts.overlap_m, 0.0, None))
    pair_tangent = adapter.law.normal_stiffness(law_overlap, contacts.radius_m, contacts.partner_radius_m)
    expected = pair_tangent
    if adapter.proportional_loading_tangent:
        expected = lateral_extension.proportional_loading_tangent(pair_tangent, law_force,
                                                                  law_overlap - contacts.overlap_m)
    uncapped = loaded & (adhesion < 0.99 * law_force / 3.0)
    light = light_contact_check(adapter)
    Path(out_file).write_text(json.dumps({**light,
        "contacts": int(len(physics)), "loaded": int(loaded.sum()), "normal_angle_max": angle,
        "offset_rel_diff_max": float(np.max(np.abs(offsets - reference)) / np.max(reference)),
        "offset_to_overlap_max": float(np.max(reference[loaded] / contacts.overlap_m[loaded])),
        "fixed_point_rel_diff_max": float(np.max(np.abs(carried - law_force)) / np.mean(law_force[loaded])),
        "self_consistent_change": adapter.self_consistent_change,
        "uncapped": int(uncapped.sum()),
        "tangent_rel_diff_max": float(np.max(np.abs(carried_tangent[uncapped] / expected[uncapped] - 1))),
        "coupled_over_pair_max": float(np.max(expected[loaded] / pair_tangent[loaded]))}))
    return 0


if __name__ == "__main__":
    run_main(main, sys.argv[1:])
