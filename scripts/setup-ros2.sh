#!/usr/bin/env bash
# What the ROS 2 part of pile needs on a development or CI machine. Idempotent: does nothing
# when everything is there. pile itself needs no ROS installation (ros2-client is pure Rust);
# the interoperability test needs Cyclone DDS's Python binding (a PyPI wheel with the C library).
set -euo pipefail

python=${PYTHON:-python3}
if ! command -v "$python" >/dev/null; then
    echo "setup-ros2: $python not found; install Python 3 for the cyclonedds interop test" >&2
    exit 1
fi
if ! "$python" -c "import cyclonedds" 2>/dev/null; then
    echo "setup-ros2: installing cyclonedds (PyPI)"
    "$python" -m pip install --quiet "cyclonedds>=0.10"
fi
"$python" -c "import cyclonedds" 
echo "setup-ros2: ok"
