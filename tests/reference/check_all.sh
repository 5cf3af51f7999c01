#!/bin/sh
# Renders every reference case of ../shared/reference at full resolution and prints the
# per-case agreement table (region means vs Mitsuba with z-scores, per-pixel chi2, our
# time vs Mitsuba's recorded time). Usage:
#   tests/reference/check_all.sh [BUILD_DIR]            # the cases' own spp (long: ~1 h)
#   CL_REF_SPP=1024 tests/reference/check_all.sh        # fewer samples
#   CL_REF_CASE=env_mirror tests/reference/check_all.sh # one case
set -e
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../../build}
exec "$build/tests/test_image" "[.full]" --durations no
