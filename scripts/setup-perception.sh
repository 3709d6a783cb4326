#!/usr/bin/env bash
# Debian packages that pile's perception needs (to be folded into the project's setup).
#   libopencv-dev clang libclang-dev : the `opencv` crate (imgproc, video) binds the
#                                      system OpenCV 4 through libclang at build time
#   pcl-tools libpcl-dev             : only for the PCL baseline of benches/perception.rs
#                                      (shared/bench/pcl_baseline.cpp); not for building pile
set -euo pipefail
apt-get update
apt-get install -y --no-install-recommends libopencv-dev clang libclang-dev
if [[ "${PILE_PCL_BASELINE:-0}" == 1 ]]; then
    apt-get install -y --no-install-recommends pcl-tools libpcl-dev g++ pkg-config
fi
