"""Reusable pattern snippets: the texture, noise and normal-map idioms a TD writes
again and again. Each one adds its parameters, helper functions and body lines to a
Shader and returns the name (or expression) that the closures then use.
"""

from .osl import col, fnum

TEX_DIR = "textures/"


def tex(name):
    return TEX_DIR + name + ".exr"


# -- helper functions ------------------------------------------------------------

FBM_LOOP = """
// Fractal sum of signed Perlin noise, four octaves.
float fbm(point p, float lacunarity, float gain)
{
    float sum = 0.0;
    float amp = 0.5;
    point pp = p;
    for (int i = 0; i < 4; i++) {
        sum += amp * noise("perlin", pp);
        pp *= lacunarity;
        amp *= gain;
    }
    return sum;
}
"""

FBM_UNROLLED = """
// Three octaves of signed Perlin noise; the odd lacunarities avoid grid artefacts.
float fbm3(point p)
{
    float n = 0.5 * noise("perlin", p);
    n += 0.25 * noise("perlin", p * 2.03);
    n += 0.125 * noise("perlin", p * 4.01);
    return n;
}
"""

REMAP = """
float remap(float x, float lo, float hi)
{
    return lo + (hi - lo) * clamp(x, 0.0, 1.0);
}
"""

ALPHA = """
// Artists' roughness to the microfacet alpha (the usual squared mapping).
float roughness_to_alpha(float r)
{
    float rc = clamp(r, 0.0, 1.0);
    return rc * rc;
}
"""

SCHLICK_WEIGHT = """
float schlick_weight(float cos_theta)
{
    float m = clamp(1.0 - cos_theta, 0.0, 1.0);
    float m2 = m * m;
    return m2 * m2 * m;
}
"""

CHECKER = """
float checker(float s, float t, float freq)
{
    float cs = fmod(floor(s * freq), 2.0);
    float ct = fmod(floor(t * freq), 2.0);
    if (cs == ct)
        return 1.0;
    return 0.0;
}
"""

HUE_JITTER = """
// Varies a base colour a little per cell, as real batches of paint or wood do.
color jitter_colour(color base, point p, float amount)
{
    color n = cellnoise(p);
    return clamp(base * (1.0 + amount * (2.0 * n - 1.0)), 0.0, 1.0);
}
"""


def fbm_call(sh, rng, point_expr):
    """Returns a float expression of fractal noise at point_expr (in [-1, 1] roughly)."""
    if rng.random() < 0.35:
        sh.function("fbm", FBM_LOOP)
        return "fbm(%s, 2.0, 0.5)" % point_expr
    sh.function("fbm3", FBM_UNROLLED)
    return "fbm3(%s)" % point_expr


def alpha_of(sh, rng, rough):
    """Roughness to alpha, sometimes through a helper function."""
    if rng.random() < 0.4:
        sh.function("roughness_to_alpha", ALPHA)
        return "roughness_to_alpha(%s)" % rough
    return "%s * %s" % (rough, rough)


def tangent(sh, rng, normal="N"):
    """Declares a tangent U for anisotropic lobes and returns its name."""
    if rng.random() < 0.5:
        sh.line("vector U = normalize(dPdu);")
    else:
        sh.line("vector U = normalize(cross(%s, dPdv));" % normal)
    return "U"


# -- colour sources --------------------------------------------------------------

def albedo(sh, rng, base, name="base_color", allow_texture=True, label="Base colour"):
    """A base colour: constant, textured, procedural noise or checker."""
    p = sh.cparam(name, base, label)
    choice = rng.random()
    if not allow_texture or choice < 0.35:
        return p
    var = name.replace("_color", "") + "_albedo"
    if choice < 0.6:
        tiling = sh.fparam(name + "_tiling", rng.choice([1.0, 2.0, 4.0, 8.0]), "Texture repeats per UV unit", 0.01, 64.0)
        if rng.random() < 0.3:
            mapname = sh.sparam(name + "_map", tex(rng.choice(["noise_colour", "checker", "noise_grey"])), "Albedo texture")
        else:
            mapname = '"%s"' % tex(rng.choice(["noise_colour", "checker", "noise_grey", "gradient"]))
        # texture()'s result type comes from the variable it initialises: keep it alone.
        sh.line("color %s_tex = texture(%s, u * %s, v * %s);" % (var, mapname, tiling, tiling))
        sh.line("color %s = %s * %s_tex;" % (var, p, var))
    elif choice < 0.85:
        scale = sh.fparam(name + "_noise_scale", rng.choice([2.0, 5.0, 10.0, 25.0]), "Noise frequency", 0.0, 100.0)
        other = tuple(min(1.0, c * rng.uniform(0.4, 0.9)) for c in base)
        sh.line("float %s_n = %s;" % (var, fbm_call(sh, rng, "P * " + scale)))
        sh.line("color %s = mix(%s, %s, clamp(0.5 + %s_n, 0.0, 1.0));" % (var, col(other), p, var))
    else:
        sh.function("checker", CHECKER)
        freq = sh.fparam(name + "_checks", rng.choice([4.0, 8.0, 16.0]), "Checks per UV unit", 1.0, 64.0)
        other = tuple(c * 0.3 for c in base)
        sh.line("color %s = mix(%s, %s, checker(u, v, %s));" % (var, col(other), p, freq))
    return var


def roughness(sh, rng, value, name="roughness", allow_texture=True):
    """A roughness in [0, 1]: constant, noise-modulated or read from a texture."""
    p = sh.fparam(name, value, "Surface roughness", 0.0, 1.0)
    choice = rng.random()
    if choice < 0.5:
        return p
    var = name + "_final"
    if choice < 0.8 or not allow_texture:
        var_amt = sh.fparam(name + "_variation", round(rng.uniform(0.05, 0.3), 3), "Roughness variation", 0.0, 1.0)
        scale = fnum(rng.choice([3.0, 8.0, 20.0, 50.0]))
        sh.line("float %s = clamp(%s + %s * %s, 0.0, 1.0);" % (var, p, var_amt, fbm_call(sh, rng, "P * " + scale)))
    else:
        tiling = fnum(rng.choice([1.0, 2.0, 3.0]))
        sh.line('float %s_map = texture("%s", u * %s, v * %s);' % (name, tex("scratches"), tiling, tiling))
        sh.line("float %s = mix(%s, %s * 0.4, %s_map);" % (var, p, p, name))
    return var


# -- normals ---------------------------------------------------------------------

def perturbed_normal(sh, rng, kinds=("none", "noise", "cells", "map", "bumpfn"), weights=None):
    """Returns the name of the shading normal (N or a perturbed one)."""
    kind = rng.choices(kinds, weights=weights)[0] if weights else rng.choice(kinds)
    if kind == "none":
        return "N"
    if kind == "noise":
        amount = sh.fparam("bump_amount", round(rng.uniform(0.02, 0.25), 3), "Bump strength", 0.0, 1.0)
        freq = sh.fparam("bump_frequency", rng.choice([10.0, 30.0, 80.0, 200.0]), "Bump frequency", 0.0, 1000.0)
        sh.line("vector bump_dir = snoise(P * %s);" % freq)
        sh.line("normal Nb = normalize(N + %s * bump_dir);" % amount)
        return "Nb"
    if kind == "cells":
        depth = sh.fparam("dent_depth", round(rng.uniform(0.05, 0.3), 3), "Dent depth (hammered look)", 0.0, 1.0)
        freq = sh.fparam("dent_frequency", rng.choice([8.0, 15.0, 40.0]), "Dents per unit", 0.0, 200.0)
        sh.line("vector dent = cellnoise(P * %s);" % freq)
        sh.line("normal Nb = normalize(N + %s * (dent - vector(0.5)));" % depth)
        return "Nb"
    if kind == "map":
        strength = sh.fparam("normal_strength", round(rng.uniform(0.3, 1.0), 2), "Normal map strength", 0.0, 2.0)
        tiling = fnum(rng.choice([1.0, 2.0, 4.0]))
        sh.line('color nmap = texture("%s", u * %s, v * %s);' % (tex("normal_bumps"), tiling, tiling))
        sh.line("vector tn = vector(nmap) * 2.0 - vector(1.0);")
        sh.line("vector Tn = normalize(dPdu);")
        sh.line("vector Bn = normalize(cross(N, Tn));")
        sh.line("normal Nb = normalize(%s * (tn[0] * Tn + tn[1] * Bn) + tn[2] * N);" % strength)
        return "Nb"
    # bump through calculatenormal of a displaced position
    amount = sh.fparam("bump_height", round(rng.uniform(0.001, 0.02), 4), "Bump height in scene units", 0.0, 0.1)
    freq = fnum(rng.choice([5.0, 12.0, 40.0]))
    sh.line("float height = %s;" % fbm_call(sh, rng, "P * " + freq))
    sh.line("normal Nb = normalize(calculatenormal(P + %s * height * N));" % amount)
    return "Nb"


# -- wrappers --------------------------------------------------------------------

def cutout(sh, rng, surface_expr, source=None):
    """Wraps a surface in a MaterialX-style opacity cutout; returns the new expression."""
    source = source or rng.choice(["texture", "param", "noise", "stripes"])
    if source == "param":
        op = sh.fparam("opacity", round(rng.uniform(0.3, 0.95), 2), "Opacity (1 = opaque)", 0.0, 1.0)
    elif source == "texture":
        th = sh.fparam("opacity_threshold", 0.5, "Alpha-test threshold", 0.0, 1.0)
        sh.line('float mask_alpha = texture("%s", u, v);' % tex(rng.choice(["mask_stripes", "checker"])))
        sh.line("float opacity = step(%s, mask_alpha);" % th)
        op = "opacity"
    elif source == "stripes":
        n = sh.fparam("hole_count", rng.choice([6.0, 10.0, 20.0]), "Holes per UV unit", 1.0, 100.0)
        r = sh.fparam("hole_radius", round(rng.uniform(0.2, 0.4), 2), "Hole radius in cells", 0.0, 0.5)
        sh.line("float cu = fmod(u * %s, 1.0) - 0.5;" % n)
        sh.line("float cv = fmod(v * %s, 1.0) - 0.5;" % n)
        sh.line("float opacity = smoothstep(%s - 0.02, %s + 0.02, sqrt(cu * cu + cv * cv));" % (r, r))
        op = "opacity"
    else:
        sh.line("float opacity = smoothstep(0.45, 0.55, 0.5 + %s);" % fbm_call(sh, rng, "P * 6.0"))
        op = "opacity"
    if rng.random() < 0.5:
        return "(1.0 - %s) * transparent() + %s * %s" % (op, op, surface_expr)
    return "%s * %s + (1.0 - %s) * transparent()" % (op, surface_expr, op)


def add_emission(sh, rng, expr, colour=(1.0, 0.9, 0.7), strength=1.0):
    ec = sh.cparam("emission_color", colour, "Emission colour")
    es = sh.fparam("emission_strength", strength, "Emission strength", 0.0, 1000.0)
    if rng.random() < 0.5:
        return "%s + uniform_edf(%s * %s)" % (expr, es, ec)
    return "%s + %s * %s * emission()" % (expr, es, ec)
