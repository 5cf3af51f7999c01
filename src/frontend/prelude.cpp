#include "frontend/prelude.h"

#include <iterator>

namespace cl {

std::string_view stdosl_prelude_source() {
    static constexpr std::string_view src = R"OSL(
int    mod (int    a, int    b) { return a - b*(int)floor(a/b); }
point  mod (point  a, point  b) { return a - b*floor(a/b); }
vector mod (vector a, vector b) { return a - b*floor(a/b); }
normal mod (normal a, normal b) { return a - b*floor(a/b); }
color  mod (color  a, color  b) { return a - b*floor(a/b); }
point  mod (point  a, float  b) { return a - b*floor(a/b); }
vector mod (vector a, float  b) { return a - b*floor(a/b); }
normal mod (normal a, float  b) { return a - b*floor(a/b); }
color  mod (color  a, float  b) { return a - b*floor(a/b); }
float  mod (float  a, float  b) { return a - b*floor(a/b); }

float __stdosl_sqr(float x) { return x*x; }

void fresnel (vector I, normal N, float eta,
              output float Kr, output float Kt,
              output vector R, output vector T)
{
    float c = dot(I, N);
    if (c < 0)
        c = -c;
    R = reflect(I, N);
    float g = 1.0 / __stdosl_sqr(eta) - 1.0 + c * c;
    if (g >= 0.0) {
        g = sqrt (g);
        float beta = g - c;
        float F = (c * (g+c) - 1.0) / (c * beta + 1.0);
        F = 0.5 * (1.0 + __stdosl_sqr(F));
        F *= __stdosl_sqr (beta / (g+c));
        Kr = F;
        Kt = (1.0 - Kr) * eta*eta;
        T = refract(I, N, eta);
    } else {
        Kr = 1.0;
        Kt = 0.0;
        T = vector (0,0,0);
    }
}

void fresnel (vector I, normal N, float eta,
              output float Kr, output float Kt)
{
    vector R, T;
    fresnel(I, N, eta, Kr, Kt, R, T);
}

float aastep (float edge, float s, float dedge, float ds) {
    float width = fabs(dedge) + fabs(ds);
    float halfwidth = 0.5*width;
    float e1 = edge-halfwidth;
    return (s <= e1) ? 0.0 : ((s >= (edge+halfwidth)) ? 1.0 : (s-e1)/width);
}
float aastep (float edge, float s, float ds) {
    return aastep (edge, s, filterwidth(edge), ds);
}
float aastep (float edge, float s) {
    return aastep (edge, s, filterwidth(edge), filterwidth(s));
}

void artistic_ior(color reflectivity, color edge_tint, output color ior, output color extinction)
{
    color r = clamp(reflectivity, 0.0, 0.99);
    color r_sqrt = sqrt(r);
    color n_min = (1.0 - r) / (1.0 + r);
    color n_max = (1.0 + r_sqrt) / (1.0 - r_sqrt);
    ior = mix(n_max, n_min, edge_tint);

    color np1 = ior + 1.0;
    color nm1 = ior - 1.0;
    color k2 = (np1*np1 * r - nm1*nm1) / (1.0 - r);
    k2 = max(k2, 0.0);
    extinction = sqrt(k2);
}

// appleseed's as_osl_extensions.h (not in the corpus): the largest/smallest component.
float max(color c) { return max(c[0], max(c[1], c[2])); }
float min(color c) { return min(c[0], min(c[1], c[2])); }

int iscameraray () { return raytype("camera"); }
int isdiffuseray () { return raytype("diffuse"); }
int isglossyray () { return raytype("glossy"); }
int isshadowray () { return raytype("shadow"); }
)OSL";
    return src;
}

const PreludeConstant* stdosl_constants(size_t* count) {
    static constexpr PreludeConstant k[] = {
        {"M_PI", 3.1415926535897932},   {"M_PI_2", 1.5707963267948966},  {"M_PI_4", 0.7853981633974483},
        {"M_2_PI", 0.6366197723675813}, {"M_2PI", 6.2831853071795865},   {"M_4PI", 12.566370614359173},
        {"M_2_SQRTPI", 1.1283791670955126}, {"M_E", 2.7182818284590452}, {"M_LN2", 0.6931471805599453},
        {"M_LN10", 2.3025850929940457}, {"M_LOG2E", 1.4426950408889634}, {"M_LOG10E", 0.4342944819032518},
        {"M_SQRT2", 1.4142135623730950}, {"M_SQRT1_2", 0.7071067811865475},
    };
    *count = std::size(k);
    return k;
}

}  // namespace cl
