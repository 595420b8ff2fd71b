//! `qgc-plan`: one QGroundControl `.plan` mission per drone that a PX4 vehicle flies as planned.
//!
//! Local east-north-up coordinates (x east, y north, z up, metres) are converted to WGS84
//! around `--origin LAT,LON,ALT` with `map_3d` (ellipsoidal ENU to ECEF to geodetic, not a
//! flat-earth approximation). `ALT` is the home altitude above mean sea level, as PX4's home
//! position and `MAV_FRAME_GLOBAL` altitudes are: the conversion runs on the ellipsoid at that
//! height, which moves horizontal positions by less than `2e-5` of their distance from the
//! origin for any geoid separation on Earth (at most about 106 m). Every item's altitude is
//! relative to home (`MAV_FRAME_GLOBAL_RELATIVE_ALT`), on the ground under the drone's start:
//! the scene's floor, or `z = 0` without one.
//!
//! The mission, in order:
//! 1. `MAV_CMD_NAV_TAKEOFF` (22) to the start's altitude, above the start;
//! 2. `MAV_CMD_DO_CHANGE_SPEED` (178) to the speed of the first leg, then one after every
//!    waypoint whose next leg's planned speed (to the mm/s) differs from the current one: the
//!    planned speed of a leg is its length over the time the timed trajectory takes for it, so
//!    the vehicle keeps the plan's pace (the deconfliction of delays and slower flights survives
//!    the export);
//! 3. one `MAV_CMD_NAV_WAYPOINT` (16) per waypoint of the timed trajectory ([`super::route`]),
//!    hold time (param 1) its wait there (the start delay at the first), acceptance radius
//!    (param 2) the goal tolerance, yaw free (NaN, written `null` as QGroundControl does);
//! 4. `MAV_CMD_NAV_LAND` (21) at the last waypoint (`--end land`, the default), or
//!    `MAV_CMD_NAV_RETURN_TO_LAUNCH` (20) (`--end rtl`), or nothing (`--end hover`: PX4 holds
//!    at the last waypoint when a mission ends).

use super::folder::ResultDir;
use super::route::waypoints;
use super::{DEGREE_DECIMALS, METRE_DECIMALS, rounded};
use crate::cli::MissionEnd;
use crate::exit::Failure;
use anyhow::anyhow;
use serde_json::{Value, json};
use swarmfield::math::Vec3;

/// MAV_CMD_NAV_WAYPOINT.
pub const NAV_WAYPOINT: u32 = 16;
/// MAV_CMD_NAV_RETURN_TO_LAUNCH.
pub const NAV_RETURN_TO_LAUNCH: u32 = 20;
/// MAV_CMD_NAV_LAND.
pub const NAV_LAND: u32 = 21;
/// MAV_CMD_NAV_TAKEOFF.
pub const NAV_TAKEOFF: u32 = 22;
/// MAV_CMD_DO_CHANGE_SPEED.
pub const DO_CHANGE_SPEED: u32 = 178;
/// MAV_FRAME_MISSION: no position (commands such as a speed change).
const FRAME_MISSION: u32 = 2;
/// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude relative to the home position.
const FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
/// MAV_AUTOPILOT_PX4.
const FIRMWARE_PX4: u32 = 12;
/// MAV_TYPE_QUADROTOR.
const VEHICLE_QUADROTOR: u32 = 2;

/// A geodetic origin: degrees, and metres above mean sea level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// Latitude (degrees, -90..=90).
    pub lat_deg: f64,
    /// Longitude (degrees, -180..=180).
    pub lon_deg: f64,
    /// Altitude of the local frame's `z = 0` (metres above mean sea level).
    pub alt_m: f64,
}

impl Origin {
    /// Parses `LAT,LON,ALT`.
    pub fn parse(text: &str) -> Result<Self, Failure> {
        let bad = |rule: &str| Failure::input(anyhow!("--origin {text:?}: {rule}"));
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let [lat, lon, alt] = parts.as_slice() else {
            return Err(bad("must be LAT,LON,ALT (three comma-separated numbers)"));
        };
        let num = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
        let (Some(lat_deg), Some(lon_deg), Some(alt_m)) = (num(lat), num(lon), num(alt)) else {
            return Err(bad("every part must be a finite number"));
        };
        if !(-90.0..=90.0).contains(&lat_deg) {
            return Err(bad("latitude must be in [-90, 90] degrees"));
        }
        if !(-180.0..=180.0).contains(&lon_deg) {
            return Err(bad("longitude must be in [-180, 180] degrees"));
        }
        if alt_m.abs() > 1.0e5 {
            return Err(bad("altitude must be within 100 km of mean sea level"));
        }
        Ok(Self { lat_deg, lon_deg, alt_m })
    }

    /// Local east-north-up point (metres) to `(lat_deg, lon_deg, altitude_m)`.
    pub fn to_geodetic(self, p: Vec3) -> (f64, f64, f64) {
        let (lat, lon, h) = map_3d::enu2geodetic(
            p.x,
            p.y,
            p.z,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            self.alt_m,
            map_3d::Ellipsoid::WGS84,
        );
        (lat.to_degrees(), lon.to_degrees(), h)
    }
}

/// One mission item with QGroundControl's keys (`Altitude`, `AltitudeMode` and
/// `AMSLAltAboveTerrain` for the items with a position).
fn item(seq: usize, command: u32, frame: u32, params: [Value; 7]) -> Value {
    let mut v = json!({
        "type": "SimpleItem",
        "autoContinue": true,
        "command": command,
        "doJumpId": seq,
        "frame": frame,
        "params": params,
    });
    if frame == FRAME_GLOBAL_RELATIVE_ALT
        && let Some(obj) = v.as_object_mut()
    {
        obj.insert("Altitude".into(), params_alt(&obj["params"]));
        obj.insert("AltitudeMode".into(), json!(1));
        obj.insert("AMSLAltAboveTerrain".into(), Value::Null);
    }
    v
}

fn params_alt(params: &Value) -> Value {
    params.get(6).cloned().unwrap_or(Value::Null)
}

/// The plan of drone `i` (see the module docs).
pub fn qgc_plan(r: &ResultDir, i: usize, origin: Origin, end: MissionEnd) -> String {
    let params = &r.scenario.params;
    // The drone's own speed limit (its `[[drones]]` entry's, else the planner's).
    let max_speed = r.scenario.drones[i].limits.max_speed;
    let t = &r.timed[i].trajectory;
    let ground = r.scenario.world.effective_floor().unwrap_or(0.0);
    let home = origin.to_geodetic(Vec3::new(t.start.x, t.start.y, ground));
    let (deg, m) = (DEGREE_DECIMALS as i32, METRE_DECIMALS as i32);
    let place = |p: Vec3| {
        let (lat, lon, h) = origin.to_geodetic(p);
        (json!(rounded(lat, deg)), json!(rounded(lon, deg)), json!(rounded(h - home.2, m)))
    };
    let route = waypoints(t);
    let leg_speed = |k: usize| {
        let (a, b) = (route[k], route[k + 1]);
        let time = b.arrive_s - (a.arrive_s + a.hold_s);
        rounded(if time > 0.0 { a.position.distance(b.position) / time } else { max_speed }, m)
    };
    let mut items: Vec<Value> = Vec::new();
    let mut push = |command: u32, frame: u32, p: [Value; 7]| {
        let seq = items.len() + 1;
        items.push(item(seq, command, frame, p));
    };
    let (lat, lon, alt) = place(t.start);
    push(NAV_TAKEOFF, FRAME_GLOBAL_RELATIVE_ALT, [json!(0.0), json!(0.0), json!(0.0), Value::Null, lat, lon, alt]);
    // The speed of leg k (waypoint k to k + 1) is set once waypoint k is reached; the first
    // leg's right after the takeoff (the start waypoint is where the takeoff ends).
    let cruise = if route.len() > 1 { leg_speed(0) } else { rounded(max_speed, m) };
    let speed_item = |speed: f64| [json!(1), json!(speed), json!(-1), json!(0), json!(0), json!(0), json!(0)];
    push(DO_CHANGE_SPEED, FRAME_MISSION, speed_item(cruise));
    let mut speed = cruise;
    for (k, w) in route.iter().enumerate() {
        let (lat, lon, alt) = place(w.position);
        let accept = json!(rounded(params.goal_tolerance, m));
        push(
            NAV_WAYPOINT,
            FRAME_GLOBAL_RELATIVE_ALT,
            [json!(rounded(w.hold_s, m)), accept, json!(0.0), Value::Null, lat, lon, alt],
        );
        if k > 0 && k + 1 < route.len() {
            let s = leg_speed(k);
            if s != speed {
                push(DO_CHANGE_SPEED, FRAME_MISSION, speed_item(s));
                speed = s;
            }
        }
    }
    let last = route.last().map_or(t.end(), |w| w.position);
    match end {
        MissionEnd::Land => {
            let (lat, lon, _) = place(last);
            push(
                NAV_LAND,
                FRAME_GLOBAL_RELATIVE_ALT,
                [json!(0.0), json!(0), json!(0.0), Value::Null, lat, lon, json!(0.0)],
            );
        }
        MissionEnd::Rtl => push(NAV_RETURN_TO_LAUNCH, FRAME_MISSION, std::array::from_fn(|_| json!(0))),
        MissionEnd::Hover => {}
    }
    let plan = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "swarmfield",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_PX4,
            "vehicleType": VEHICLE_QUADROTOR,
            "cruiseSpeed": cruise,
            "hoverSpeed": cruise,
            "globalPlanAltitudeMode": 1,
            "plannedHomePosition": [rounded(home.0, deg), rounded(home.1, deg), rounded(home.2, m)],
            "items": items,
        },
        "geoFence": { "circles": [], "polygons": [], "version": 2 },
        "rallyPoints": { "points": [], "version": 2 },
    });
    serde_json::to_string_pretty(&plan).unwrap_or_default()
}
