//! Validation of the `[formation]` table: slots, optimal assignment of the drones without a
//! `goal`, the leader's route; and the reverse mapping for [`super::Scenario::to_file`].

use super::Drone;
use super::file::{DroneFile, FormationFile};
use super::validate::{Checker, MAX_MAGNITUDE, fmt_num, fmt_point, positive};
use crate::formation::{Formation, FormationShape, LeaderRoute, MAX_ASSIGNED, Member, assign_slots, slot_offsets};
use crate::math::{Real, Vec3};
use crate::params::PlannerParams;

/// At most this many route points or custom offsets.
pub const MAX_FORMATION_POINTS: usize = 100_000;

fn points(c: &mut Checker, path: &str, list: &[[f64; 3]]) -> Option<Vec<Vec3>> {
    if list.len() > MAX_FORMATION_POINTS {
        c.push(path, format!("{} entries", list.len()), format!("at most {MAX_FORMATION_POINTS} entries"));
        return None;
    }
    let mut ok = true;
    for (k, p) in list.iter().enumerate() {
        if !p.iter().all(|x| x.is_finite() && x.abs() <= MAX_MAGNITUDE) {
            c.push(
                format!("{path}[{k}]"),
                fmt_point(*p),
                "every coordinate must be a finite number of magnitude at most 1e9",
            );
            ok = false;
        }
    }
    ok.then(|| list.iter().map(|p| Vec3::from_array(*p)).collect())
}

/// Validates the table, assigns slots to the drones whose file entry has no goal, and sets
/// their goals to their slots at the end of the route. When the table is invalid those drones
/// are dropped (set to `None`), so that no check reports on their placeholder goals.
pub(super) fn resolve(
    c: &mut Checker,
    f: &FormationFile,
    params: &PlannerParams,
    files: &[DroneFile],
    drones: &mut [Option<Drone>],
) -> Option<Formation> {
    let formation = resolve_slots(c, f, params, files, drones);
    if formation.is_none() {
        for (i, d) in files.iter().enumerate() {
            if d.goal.is_none() {
                drones[i] = None;
            }
        }
    }
    formation
}

fn resolve_slots(
    c: &mut Checker,
    f: &FormationFile,
    params: &PlannerParams,
    files: &[DroneFile],
    drones: &mut [Option<Drone>],
) -> Option<Formation> {
    let names = FormationShape::ALL.iter().map(|(n, _)| format!("{n:?}")).collect::<Vec<_>>().join(", ");
    let shape = match f.shape.as_deref() {
        None => {
            c.push("formation.shape", "(missing)", format!("is required: one of {names}"));
            None
        }
        Some(name) => FormationShape::from_name(name).or_else(|| {
            c.push("formation.shape", format!("{name:?}"), format!("must be one of {names}"));
            None
        }),
    };
    // Any two members may take neighbouring slots: the spacing must keep the largest two apart.
    let largest = files
        .iter()
        .zip(drones.iter())
        .filter(|(file, _)| file.goal.is_none())
        .filter_map(|(_, d)| d.as_ref().map(|d| d.limits.safety_radius))
        .reduce(Real::max)
        .unwrap_or(params.safety_radius);
    let min_spacing = 2.0 * largest;
    let spacing = match f.spacing {
        None if shape == Some(FormationShape::Custom) => min_spacing,
        None => {
            c.push("formation.spacing", "(missing)", "is required: the distance between neighbouring slots");
            None?
        }
        Some(s) if s.is_finite() && s >= min_spacing && s <= MAX_MAGNITUDE => s,
        Some(s) => {
            c.push(
                "formation.spacing",
                fmt_num(s),
                format!("must be a finite number in [twice the safety radius ({min_spacing}), 1e9]"),
            );
            min_spacing
        }
    };
    let heading =
        c.number("formation.heading", f.heading, 0.0, |v| v.abs() <= 36_000.0, "must be in [-36000, 36000] degrees");
    let pitch = c.number("formation.pitch", f.pitch, 0.0, |v| v.abs() <= 90.0, "must be in [-90, 90] degrees");
    let route = match &f.route {
        None => None,
        Some(r) if r.is_empty() => {
            c.push("formation.route", "[]", "must hold at least one [x, y, z] point");
            None
        }
        Some(r) => points(c, "formation.route", r),
    };
    let center = match (f.center, &route) {
        (None, Some(r)) => r.first().copied(),
        (v, _) => c.point("formation.center", v),
    };
    let speed = match (&f.route, f.speed) {
        (None, Some(v)) => {
            c.push("formation.speed", fmt_num(v), "is only used with formation.route");
            None
        }
        (None, None) => None,
        (Some(_), None) => Some(0.5 * params.max_speed),
        (Some(_), Some(v)) => {
            let max = params.max_speed;
            let s = c.number("formation.speed", Some(v), 0.5 * max, positive, "must be > 0");
            if s > max {
                c.push(
                    "formation.speed",
                    fmt_num(v),
                    format!("must not exceed planner.max_speed ({max}): the drones could not keep up"),
                );
            }
            Some(s)
        }
    };
    let members: Vec<usize> = (0..files.len()).filter(|&i| files[i].goal.is_none()).collect();
    if members.len() > MAX_ASSIGNED {
        c.push(
            "formation",
            format!("{} drones without a goal", members.len()),
            format!("at most {MAX_ASSIGNED} drones fly in a formation"),
        );
        return None;
    }
    let offsets = match (shape?, &f.offsets) {
        (FormationShape::Custom, None) => {
            c.push("formation.offsets", "(missing)", "is required for shape = \"custom\": a list of [x, y, z]");
            None?
        }
        (FormationShape::Custom, Some(o)) => {
            let o = points(c, "formation.offsets", o)?;
            if o.len() < members.len() {
                c.push(
                    "formation.offsets",
                    format!("{} offsets", o.len()),
                    format!("must hold at least one slot per drone without a goal ({})", members.len()),
                );
                return None;
            }
            o
        }
        (_, Some(_)) => {
            c.push("formation.offsets", "(given)", "is only used with shape = \"custom\"");
            return None;
        }
        (s, None) => slot_offsets(s, members.len(), spacing),
    };
    let center = center?;
    let route = match (route, speed) {
        (Some(points), Some(speed)) => {
            let rest = if f.center.is_some() { &points[..] } else { &points[1..] };
            let mut path = vec![center];
            // Repeated points add nothing (and a file written by `to_file` repeats the centre).
            for &p in rest {
                if path.last() != Some(&p) {
                    path.push(p);
                }
            }
            let extent = offsets.iter().map(|o| o.length()).fold(0.0, Real::max);
            Some(LeaderRoute::new(path, speed, extent.max(spacing)))
        }
        _ => None,
    };
    let mut formation = Formation {
        shape: shape?,
        spacing,
        center,
        heading_deg: heading,
        pitch_deg: pitch,
        offsets,
        route,
        members: Vec::new(),
    };
    // Slots far out (a huge spacing or offset) would overflow: every slot must be finite.
    let end = formation.duration_s();
    for k in 0..formation.offsets.len() {
        let (a, b) = (formation.slot_position(k, 0.0), formation.slot_position(k, end));
        if !(a.is_finite() && b.is_finite() && a.abs().max_element() < 1e15 && b.abs().max_element() < 1e15) {
            c.push(
                "formation",
                format!("slot {k} at [{:.3e}, {:.3e}, {:.3e}]", a.x, a.y, a.z),
                "every slot must lie within 1e15 units of the origin (check spacing and offsets)",
            );
            return None;
        }
    }
    let starts: Vec<Option<Vec3>> = members.iter().map(|&i| drones[i].as_ref().map(|d| d.start)).collect();
    if starts.iter().any(Option::is_none) {
        return None;
    }
    let starts: Vec<Vec3> = starts.into_iter().flatten().collect();
    let slots_now: Vec<Vec3> = (0..formation.offsets.len()).map(|k| formation.slot_position(k, 0.0)).collect();
    let assignment = assign_slots(&starts, &slots_now);
    if assignment.len() != members.len() {
        if members.is_empty() {
            return Some(formation);
        }
        c.push("formation", format!("{} slots", slots_now.len()), "cannot hold every drone without a goal");
        return None;
    }
    for (&i, &slot) in members.iter().zip(&assignment) {
        formation.members.push(Member { drone: i, slot });
        if let Some(d) = drones[i].as_mut() {
            d.goal = formation.slot_position(slot, end);
        }
    }
    Some(formation)
}

/// The formation as written in a file.
pub(super) fn to_file(f: &Formation) -> FormationFile {
    FormationFile {
        shape: Some(f.shape.name().to_owned()),
        spacing: Some(f.spacing),
        center: Some(f.center.to_array()),
        heading: Some(f.heading_deg),
        pitch: Some(f.pitch_deg),
        offsets: (f.shape == FormationShape::Custom).then(|| f.offsets.iter().map(|o| o.to_array()).collect()),
        route: f.route.as_ref().map(|r| {
            let skip = usize::from(r.points.len() > 1);
            r.points.iter().skip(skip).map(|p| p.to_array()).collect()
        }),
        speed: f.route.as_ref().map(|r| r.speed),
    }
}
