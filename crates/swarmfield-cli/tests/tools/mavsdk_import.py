#!/usr/bin/env python3
"""Imports QGroundControl .plan files with MAVSDK's own importer, as a flight stack's ground
software would: `MissionRaw.import_qgroundcontrol_mission` (MAVSDK-Python 4.x).

MAVSDK's importer needs a connected vehicle: a PX4 quadrotor HEARTBEAT sent with pymavlink
over UDP on localhost is enough. Prints one JSON line per file,
`{"path": ..., "items": [[command, frame, param1, param2, param3, param4, x, y, z], ...]}` (a NaN
parameter, such as a free yaw, as null); any import error ends with exit status 1 and the file
named.

Usage: mavsdk_import.py PLAN [PLAN ...]
"""

import json
import math
import socket
import sys
import threading
import time

import mavsdk
from mavsdk.component_type import ComponentType
from mavsdk.plugins.mission_raw import MissionRaw
from pymavlink import mavutil


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main(paths):
    port = free_udp_port()
    stop = threading.Event()

    def heartbeat():
        link = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1, source_component=1)
        mav = mavutil.mavlink
        while not stop.is_set():
            link.mav.heartbeat_send(mav.MAV_TYPE_QUADROTOR, mav.MAV_AUTOPILOT_PX4, 0, 0, mav.MAV_STATE_STANDBY)
            time.sleep(0.1)

    beat = threading.Thread(target=heartbeat, daemon=True)
    beat.start()
    config = mavsdk.Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    sdk = mavsdk.Mavsdk(config)
    sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
    system = sdk.first_autopilot(10.0)
    if system is None:
        print("no vehicle connected within 10 s", file=sys.stderr)
        return 1
    mission = MissionRaw(system)
    status = 0
    for path in paths:
        try:
            data = mission.import_qgroundcontrol_mission(path)
        except Exception as e:  # MissionRawError and anything the binding raises
            print(f"{path}: {e}", file=sys.stderr)
            status = 1
            continue
        def number(v):
            return None if isinstance(v, float) and math.isnan(v) else v

        items = [
            [number(v) for v in (i.command, i.frame, i.param1, i.param2, i.param3, i.param4, i.x, i.y, i.z)]
            for i in data.mission_items
        ]
        print(json.dumps({"path": path, "items": items}, allow_nan=False))
    stop.set()
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
