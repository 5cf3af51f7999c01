#pragma once
// The media a ray is inside: the objects with a medium whose boundary it entered and has
// not left, innermost last. A ray is inside an object after crossing its boundary
// against the outward geometric normal (the side of the shading normals), outside after
// crossing along it. The innermost object's medium is the one the ray travels in.
// Camera rays start outside every object.
#include <cstdint>

#include "render/math.h"

namespace cl::render {

struct MediumStack {
    static constexpr int kMaxDepth = 4;  // nested media deeper than this are not entered
    uint32_t object[kMaxDepth] = {};
    int count = 0;

    bool empty() const { return count == 0; }
    uint32_t innermost() const { return object[count - 1]; }

    // The ray leaves a boundary of object `obj` in direction w; `outward` is the
    // boundary's outward geometric normal there.
    void cross(uint32_t obj, Vec3 w, Vec3 outward) {
        int at = -1;
        for (int i = 0; i < count; ++i)
            if (object[i] == obj) at = i;
        if (dot(w, outward) < 0) {  // inside
            if (at < 0 && count < kMaxDepth) object[count++] = obj;
            return;
        }
        if (at < 0) return;
        for (int i = at; i + 1 < count; ++i) object[i] = object[i + 1];
        --count;
    }
};

}  // namespace cl::render
