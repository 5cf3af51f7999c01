// Writes volume_ramp.vdb, the fixture of tests/eval/test_texture3d.cpp: OIIO reads
// OpenVDB volumes but cannot write them, so the file is made once with OpenVDB and
// committed (12 KB). It is not part of the build. To regenerate it:
//   apt-get install libopenvdb-dev libboost-dev
//   g++ -std=c++17 make_volume_fixture.cpp -o /tmp/mvf -lopenvdb -ltbb -lImath-3_1 && /tmp/mvf
// Contents: one grid, "rgb" (Vec3s), 8 x 8 x 8 voxels with index (i, j, k) in [0, 8)^3,
// voxel size 1/8, so voxel (i, j, k) is centred at world (i, j, k) / 8. Its value is
// (i + 10 j + 100 k, k, 1 + i * i), a field that is linear in the first two channels
// (trilinear interpolation reproduces it exactly) and distinct per axis (a swapped axis
// shows), with a square in the third that interpolation does not reproduce.
#include <openvdb/openvdb.h>

int main() {
    openvdb::initialize();
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("rgb");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(1.0 / 8.0));
    auto voxels = grid->getAccessor();
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i)
                voxels.setValue(openvdb::Coord(i, j, k),
                                openvdb::Vec3s(float(i + 10 * j + 100 * k), float(k), float(1 + i * i)));
    openvdb::io::File file("volume_ramp.vdb");
    file.write({grid});
    file.close();
    return 0;
}
