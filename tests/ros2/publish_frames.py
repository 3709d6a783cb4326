"""Publishes sensor_msgs-shaped Image and CameraInfo with Cyclone DDS (C, via the PyPI wheel),
under ROS 2 topic and type names, so that pile's ros2-client backend can be tested against a
DDS implementation not written in Rust.

usage: publish_frames.py DOMAIN PREFIX AGE_SECONDS DURATION_SECONDS

Publishes a 64 x 48 frame at 20 Hz on rt/PREFIX/color (rgb8), rt/PREFIX/depth (32FC1) and
rt/PREFIX/camera_info, stamped AGE_SECONDS in the past, for DURATION_SECONDS. Pixel (u, v)
has colour (u, v, 200) and depth 0.5 + 0.01 u metres, NaN where u == v.
"""

import math
import struct
import sys
import time
from dataclasses import dataclass

from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, float64, int32, sequence, uint8, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.qos import Policy, Qos
from cyclonedds.topic import Topic


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Image(IdlStruct, typename="sensor_msgs::msg::dds_::Image_"):
    header: Header
    height: uint32
    width: uint32
    encoding: str
    is_bigendian: uint8
    step: uint32
    data: sequence[uint8]


@dataclass
class RegionOfInterest(IdlStruct, typename="sensor_msgs::msg::dds_::RegionOfInterest_"):
    x_offset: uint32
    y_offset: uint32
    height: uint32
    width: uint32
    do_rectify: bool


@dataclass
class CameraInfo(IdlStruct, typename="sensor_msgs::msg::dds_::CameraInfo_"):
    header: Header
    height: uint32
    width: uint32
    distortion_model: str
    d: sequence[float64]
    k: array[float64, 9]
    r: array[float64, 9]
    p: array[float64, 12]
    binning_x: uint32
    binning_y: uint32
    roi: RegionOfInterest


W, H = 64, 48


def main():
    domain, prefix, age, duration = int(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    dp = DomainParticipant(domain)
    qos = Qos(Policy.Reliability.Reliable(max_blocking_time=1000000000), Policy.History.KeepLast(1))
    writer = lambda name, ty: DataWriter(dp, Topic(dp, f"rt/{prefix}/{name}", ty), qos=qos)
    color, depth, info = writer("color", Image), writer("depth", Image), writer("camera_info", CameraInfo)
    rgb = [c for v in range(H) for u in range(W) for c in (u, v, 200)]
    d = b"".join(struct.pack("<f", math.nan if u == v else 0.5 + 0.01 * u) for v in range(H) for u in range(W))
    f, cx, cy = 52.5, 31.5, 23.5
    end = time.time() + duration
    sent = 0
    while time.time() < end:
        t = time.time() - age
        stamp = Time(sec=int(t), nanosec=int((t - int(t)) * 1e9))
        hdr = Header(stamp=stamp, frame_id="camera")
        info.write(CameraInfo(header=hdr, height=H, width=W, distortion_model="plumb_bob", d=[0.0] * 5,
                              k=[f, 0, cx, 0, f, cy, 0, 0, 1], r=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                              p=[f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0], binning_x=0, binning_y=0,
                              roi=RegionOfInterest(0, 0, 0, 0, False)))
        depth.write(Image(header=hdr, height=H, width=W, encoding="32FC1", is_bigendian=0, step=4 * W, data=list(d)))
        color.write(Image(header=hdr, height=H, width=W, encoding="rgb8", is_bigendian=0, step=3 * W, data=rgb))
        sent += 1
        time.sleep(0.05)
    print(f"published {sent} frames", flush=True)


if __name__ == "__main__":
    main()
