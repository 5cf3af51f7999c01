#pragma once
// -0 as +0: the arena hash-conses floats by their bits, and -0 and +0 are the same
// constant, so every value that may become or be compared with a term folds its zeros.
// An addition of +0 does it in one instruction (-0 + +0 = +0, every other value is kept),
// where a compare and a select per lane cost six. (Only -ffast-math would drop it, and
// the project is never built with it.)
namespace cl {

inline float without_minus_zero(float x) { return x + 0.0f; }

}  // namespace cl
