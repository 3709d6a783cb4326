"""Writes a synthetic rosbag2 (MCAP storage) with Python's `rosbags`, as another robot's
recording would be: a head camera 0.7 m above a table, pitched 50 degrees down, seeing two
boxes 8 cm tall (their top faces), 160 x 120, `bgr8` colour, `16UC1` depth in millimetres,
camera info, no camera pose. Frame 1 has the first box moved 6 px to the right.

usage: write_rosbag.py OUT_DIR [--color-encoding ENC] [--no-camera-info]

Prints the path of the .mcap file it wrote.
"""

import sys
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

W, H = 160, 120
FX = FY = 131.25
CX, CY = 79.5, 59.5
CAMERA_HEIGHT = 0.7
PITCH = np.radians(50.0)
BOX = 0.08


def plane_depth_mm(height):
    """Depth (mm) of a horizontal plane `height` metres below the camera, 0 above the horizon."""
    v = (np.arange(H)[:, None] - CY) / FY
    denom = np.cos(PITCH) * v + np.sin(PITCH) + 0 * np.arange(W)[None, :]
    z = np.where(denom > 0.05, height / np.maximum(denom, 0.05), 0.0)
    return np.round(z * 1000.0).astype(np.uint16)


def frame(shift):
    table = plane_depth_mm(CAMERA_HEIGHT)
    top = plane_depth_mm(CAMERA_HEIGHT - BOX)
    depth = table.copy()
    # A grey table with a checker texture, and no return along the top rows (as a Kinect has).
    yy, xx = np.mgrid[0:H, 0:W]
    bgr = np.zeros((H, W, 3), dtype=np.uint8)
    bgr[...] = np.where(((xx // 8 + yy // 8) % 2 == 0)[..., None], 120, 90)
    depth[:3, :] = 0
    for (x0, y0, color) in [(40 + shift, 60, (30, 30, 220)), (100, 66, (220, 60, 30))]:
        depth[y0:y0 + 22, x0:x0 + 22] = top[y0:y0 + 22, x0:x0 + 22]
        bgr[y0:y0 + 22, x0:x0 + 22] = color
        # Texture on the box, so that corners can be tracked.
        bgr[y0 + 4:y0 + 8, x0 + 4:x0 + 10] = (250, 250, 250)
        bgr[y0 + 12:y0 + 18, x0 + 14:x0 + 18] = (10, 200, 10)
    return bgr, depth


def main():
    out = Path(sys.argv[1])
    args = sys.argv[2:]
    encoding = "bgr8"
    if "--color-encoding" in args:
        encoding = args[args.index("--color-encoding") + 1]
    with_info = "--no-camera-info" not in args
    store = get_typestore(Stores.ROS2_JAZZY)
    Image = store.types["sensor_msgs/msg/Image"]
    CameraInfo = store.types["sensor_msgs/msg/CameraInfo"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    Roi = store.types["sensor_msgs/msg/RegionOfInterest"]

    with Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        color_c = writer.add_connection("/camera/color/image_raw", Image.__msgtype__, typestore=store)
        depth_c = writer.add_connection("/camera/depth/image_raw", Image.__msgtype__, typestore=store)
        info_c = writer.add_connection("/camera/color/camera_info", CameraInfo.__msgtype__, typestore=store)
        for i, shift in enumerate([0, 6]):
            t_ns = 1_700_000_000_000_000_000 + i * 500_000_000
            header = Header(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id="camera_color_optical_frame")
            bgr, depth = frame(shift)
            info = CameraInfo(
                header=header, height=H, width=W, distortion_model="plumb_bob",
                d=np.zeros(5, dtype=np.float64),
                k=np.array([FX, 0, CX, 0, FY, CY, 0, 0, 1], dtype=np.float64),
                r=np.eye(3).reshape(9), p=np.array([FX, 0, CX, 0, 0, FY, CY, 0, 0, 0, 1, 0], dtype=np.float64),
                binning_x=0, binning_y=0,
                roi=Roi(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
            )
            color = Image(header=header, height=H, width=W, encoding=encoding, is_bigendian=0,
                          step=3 * W, data=bgr.reshape(-1))
            depth_msg = Image(header=header, height=H, width=W, encoding="16UC1", is_bigendian=0,
                              step=2 * W, data=depth.astype("<u2").view(np.uint8).reshape(-1))
            if with_info:
                writer.write(info_c, t_ns, store.serialize_cdr(info, info.__msgtype__))
            writer.write(depth_c, t_ns, store.serialize_cdr(depth_msg, depth_msg.__msgtype__))
            writer.write(color_c, t_ns + 1000, store.serialize_cdr(color, color.__msgtype__))
    files = sorted(out.glob("*.mcap"))
    print(files[0])


if __name__ == "__main__":
    main()
