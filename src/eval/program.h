#pragma once
// The compiled form of a Program (internal to the eval stage): a linear list of
// instructions over registers of kBatch lanes each. compile.cpp builds it,
// evaluator.cpp runs it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "eval/evaluator.h"
#include "eval/color.h"
#include "eval/gabor.h"
#include "eval/noise.h"
#include "eval/texture.h"

namespace cl::eval {

constexpr size_t kBatch = 256;  // lanes per register: 1 KiB, so a program's temps stay in L2

// Operation codes. Componentwise scalar built-ins reuse their Fn value (the
// compiler splits triples into three scalar instructions); the rest follow.
enum class Opc : uint16_t {
    // values below kFnEnd are scalar Fn codes
    Copy = static_cast<uint16_t>(Fn::Count),
    IDiv,       // int division (truncating)
    IMod,       // int modulo (truncating)
    ToInt,      // float -> int (truncation)
    TriEq,      // d = all(a == b) over 3 lanes
    TriNe,
    Dot, Cross, Length, Distance, Normalize, Faceforward, Reflect, Refract, Rotate, Luminance,
    Blackbody, Wavelength,
    Transformc,  // colour-space conversion, aux = index into color_ops
    Backfacing,  // d = dot(I, Ng) > 0
    Noise,       // aux = index into noise_ops
    Texture,     // aux = index into texture_ops (texture() and texture3d())
    Environment, // aux = index into texture_ops
    Store,       // out[aux] channel imm = a, with NaN/Inf scrub
    MulAdd,      // d = a * b + c: a Mul whose only use is an Add, fused (same rounding)
    StoreInPlace,  // out[aux] channel imm was written by its producer: NaN/Inf scrub in place
    MulMulAdd,     // d = a * b + c * e (s[0..3]): a MulAdd whose addend is a Mul used only there
    MulAddClamp,     // d = clamp(a * b + c, s[3], s[4]): a Clamp of a MulAdd used only there
    MulMulAddClamp,  // d = clamp(a * b + c * e, s[4], s[5]): a Clamp of a MulMulAdd used only there
};

// The multiply-add family (MulAdd, MulMulAdd and their clamped forms). Writing an
// output (aux != 0), one of these checks its results for NaN/Inf in the loop that
// computes them, and no Store follows it.
inline bool is_affine(uint16_t op) {
    return op == uint16_t(Opc::MulAdd) || op == uint16_t(Opc::MulMulAdd) || op == uint16_t(Opc::MulAddClamp) ||
           op == uint16_t(Opc::MulMulAddClamp);
}
constexpr uint16_t kFnEnd = static_cast<uint16_t>(Fn::Count);

// Register ids index the evaluator's register table. The destinations of a Texture
// instruction are registers of their own (never shared with another value), so that
// on the direct path the evaluator can point them at the resident texels instead of
// copying (read-only: no other instruction writes them). Each instruction names up to three destination
// lanes and twelve sources (four triples); unused ones are 0.
//
// A scalar op (opcode < kFnEnd, or of the multiply-add family) whose only use is a
// Store writes the output directly: its aux is then the output slot + 1 (root * 3 +
// channel + 1), and the Store becomes a StoreInPlace (dropped after an affine op,
// which checks its own results). konst has bit j set when source j is the same
// in every lane (a constant, or a uniform input), so that the loop reads it once.
struct Instr {
    uint16_t op;
    uint16_t nargs = 0;  // scalar ops: arity
    uint32_t aux = 0;
    uint32_t konst = 0;
    uint32_t d[3] = {0, 0, 0};
    uint32_t s[12] = {};
};

enum class SlotKind : uint8_t { Temp, Const, Input };

// Fixed input channels (the shader globals), in this order after the constants.
enum InputChannel : uint32_t {
    kInU, kInV, kInP0, kInP1, kInP2, kInN0, kInN1, kInN2, kInNg0, kInNg1, kInNg2,
    kInI0, kInI1, kInI2, kInDPdu0, kInDPdu1, kInDPdu2, kInDPdv0, kInDPdv1, kInDPdv2,
    kInTime, kInZero, kInOne, kInCount
};

struct NoiseOp {
    NoiseKind kind;
    int dims;          // 1..4 input dimensions
    bool periodic;
    int channels;      // 1 or 3 outputs
    GaborOptions gabor;  // kind Gabor: the call's constant options
};

struct TextureOpDesc {
    TextureCache* cache;
    int id;            // file id in the cache
    std::shared_ptr<const ColorTransform> color;  // to scene-linear, or null
    TextureOptions opt;
    int channels;      // result channels (1 or 3)
    bool has_derivs;   // s[4..7] hold dsdx, dtdx, dsdy, dtdy
    bool volume = false;  // texture3d(): s[0..2] hold P
    // Options that vary per point: bit kLane* set when its register holds the values.
    uint8_t lane = 0;
};
// The source slot of each per-point texture option (free slots of a Texture op).
enum LaneSlot : uint32_t { kLaneSblur = 8, kLaneTblur = 9, kLaneSwidth = 10, kLaneTwidth = 11, kLaneRblur = 3 };
inline uint8_t lane_bit(LaneSlot s) {
    return uint8_t(1u << (s == kLaneRblur ? 4 : s - kLaneSblur));
}

struct ColorOp {
    int from, to;  // ColorModel values (see compile.cpp)
};

struct Program::Impl {
    std::vector<Instr> code;
    // Registers: [0, temps) scratch, [temps, temps + consts) constants, then kInCount inputs.
    uint32_t temps = 0;
    std::vector<float> consts;
    uint32_t input_base() const { return temps + static_cast<uint32_t>(consts.size()); }
    std::vector<int> root_channels;
    std::vector<NoiseOp> noise_ops;
    std::vector<TextureOpDesc> texture_ops;
    std::vector<ColorOp> color_ops;
    std::vector<std::string> texture_where;  // "file:line:col" of each texture op, for run-time errors
    uint64_t serial = 0;                     // unique per compiled program (scratch reuse)
    std::string describe() const;  // a listing, for debugging and tests
};

}  // namespace cl::eval
