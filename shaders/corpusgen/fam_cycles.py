"""Materials for Blender Cycles' renderer-specific closures.

They do not include stdcycles.h: each shader declares the closures it calls as
renderer builtins, with exactly the stdcycles.h signature.
"""

from . import patterns as pt
from .data import METAL_F0
from .osl import Shader, col, fnum

B = " [[ int builtin = 1 ]];"
DECLS = {
    "diffuse_ramp": "closure color diffuse_ramp(normal N, color colors[8])" + B,
    "phong_ramp": "closure color phong_ramp(normal N, float exponent, color colors[8])" + B,
    "diffuse_toon": "closure color diffuse_toon(normal N, float size, float smooth)" + B,
    "glossy_toon": "closure color glossy_toon(normal N, float size, float smooth)" + B,
    "ashikhmin_velvet": "closure color ashikhmin_velvet(normal N, float sigma)" + B,
    "sheen": "closure color sheen(normal N, float roughness)" + B,
    "ambient_occlusion": "closure color ambient_occlusion()" + B,
    "microfacet_f82_tint": "closure color microfacet_f82_tint(string distribution, vector N, vector T, float ax, float ay, color f0, color f82)" + B,
    "microfacet_multi_ggx_glass": "closure color microfacet_multi_ggx_glass(normal N, float ag, float eta, color C)" + B,
    "microfacet_multi_ggx_aniso": "closure color microfacet_multi_ggx_aniso(normal N, vector T, float ax, float ay, color C)" + B,
    "thin_glass": "closure color thin_glass(normal N, vector T, color reflection, color transmission, float ior, float roughness, float thinfilm_thickness, float thinfilm_ior)" + B,
    "thin_subsurface": "closure color thin_subsurface(normal N, vector T, color C, float anisotropy, float roughness)" + B,
    "bssrdf": "closure color bssrdf(string method, normal N, vector radius, color albedo)" + B,
    "hair_reflection": "closure color hair_reflection(normal N, float roughnessu, float roughnessv, vector T, float offset)" + B,
    "hair_transmission": "closure color hair_transmission(normal N, float roughnessu, float roughnessv, vector T, float offset)" + B,
    "hair_chiang": "closure color hair_chiang(normal N, color sigma, float roughnessu, float roughnessv, float coat, float alpha, float eta)" + B,
    "hair_huang": "closure color hair_huang(normal N, color sigma, float roughness, float tilt, float eta, float aspect_ratio, float r_lobe, float tt_lobe, float trt_lobe)" + B,
    "henyey_greenstein": "closure color henyey_greenstein(float g)" + B,
    "fournier_forand": "closure color fournier_forand(float B, float IOR)" + B,
    "draine": "closure color draine(float g, float alpha)" + B,
    "rayleigh": "closure color rayleigh()" + B,
    "absorption": "closure color absorption()" + B,
    "ray_portal_bsdf": "closure color ray_portal_bsdf(vector position, vector direction)" + B,
}


def _declare(sh, *names):
    for n in names:
        sh.declare_builtin(DECLS[n])


def _ramp(sh, rng):
    a = rng.choice([(0.05, 0.02, 0.1), (0.1, 0.05, 0.02), (0.0, 0.05, 0.1)])
    b = rng.choice([(0.9, 0.6, 0.4), (0.8, 0.9, 1.0), (1.0, 0.9, 0.5)])
    entries = []
    for i in range(8):
        t = i / 7.0
        entries.append(col(tuple(round(a[c] + (b[c] - a[c]) * t, 3) for c in range(3))))
    sh.line("color ramp[8] = {")
    for i, e in enumerate(entries):
        sh.line("    %s%s" % (e, "," if i < 7 else ""))
    sh.line("};")
    return "ramp"


def cycles(rng, name, variant):
    kind = "volume" if variant.startswith("volume_") else "surface"
    sh = Shader(name, kind, "Cycles %s" % variant.replace("_", " "), rng)
    sh.header.append("Cycles-specific closures (%s), declared as renderer builtins." % variant.replace("_", " "))
    if variant == "toon_cel":
        _declare(sh, "diffuse_toon", "glossy_toon")
        c = sh.cparam("base_color", rng.choice([(0.8, 0.3, 0.2), (0.2, 0.5, 0.8), (0.9, 0.8, 0.3)]), "Paint colour")
        size = sh.fparam("size", round(rng.uniform(0.3, 0.7), 2), "Size of the lit band", 0.0, 1.0)
        sm = sh.fparam("smooth", round(rng.uniform(0.0, 0.1), 3), "Band edge softness", 0.0, 1.0)
        ks = sh.fparam("highlight", round(rng.uniform(0.2, 0.6), 2), "Highlight weight", 0.0, 1.0)
        sh.result("%s * diffuse_toon(N, %s, %s) + %s * glossy_toon(N, %s * 0.3, %s)" % (c, size, sm, ks, size, sm))
    elif variant == "toon_outline":
        _declare(sh, "diffuse_toon")
        c = sh.cparam("base_color", rng.choice([(0.9, 0.9, 0.85), (0.9, 0.5, 0.3), (0.4, 0.7, 0.9)]), "Paint colour")
        th = sh.fparam("outline_threshold", round(rng.uniform(0.6, 0.85), 2), "Facing ratio where the ink starts", 0.0, 1.0)
        sh.line("float edge = 1.0 - abs(dot(normalize(I), N));")
        sh.line("float ink = step(%s, edge);" % th)
        sh.result("(1.0 - ink) * %s * diffuse_toon(N, 0.5, 0.02) + ink * color(0.02) * diffuse(N)" % c)
    elif variant == "ramp_diffuse":
        _declare(sh, "diffuse_ramp")
        r = _ramp(sh, rng)
        sh.result("diffuse_ramp(N, %s)" % r)
    elif variant == "ramp_phong":
        _declare(sh, "phong_ramp")
        r = _ramp(sh, rng)
        ex = sh.fparam("exponent", rng.choice([20.0, 60.0, 200.0]), "Phong exponent", 1.0, 10000.0)
        sh.result("0.8 * diffuse(N) + 0.3 * phong_ramp(N, %s, %s)" % (ex, r))
    elif variant == "velvet":
        _declare(sh, "ashikhmin_velvet")
        c = sh.cparam("velvet_color", rng.choice([(0.4, 0.02, 0.05), (0.05, 0.05, 0.3)]), "Velvet colour")
        s = sh.fparam("sigma", round(rng.uniform(0.3, 0.8), 2), "Fibre spread", 0.0, 1.0)
        sh.result("%s * ashikhmin_velvet(N, %s) + 0.3 * %s * diffuse(N)" % (c, s, c))
    elif variant == "sheen_cloth":
        _declare(sh, "sheen")
        c = sh.cparam("cloth_color", rng.choice([(0.5, 0.4, 0.3), (0.1, 0.2, 0.05)]), "Cloth colour")
        r = sh.fparam("sheen_roughness", round(rng.uniform(0.3, 0.7), 2), "Sheen roughness", 0.0, 1.0)
        sh.result("layer(0.6 * sheen(N, %s), oren_nayar_diffuse_bsdf(N, %s, 0.8))" % (r, c))
    elif variant == "ao_dirt":
        _declare(sh, "ambient_occlusion")
        c = sh.cparam("dirt_color", (0.2, 0.15, 0.1), "Dirt colour in crevices")
        sh.result("0.7 * diffuse(N) + %s * ambient_occlusion()" % c)
    elif variant == "f82_metal":
        _declare(sh, "microfacet_f82_tint")
        metal = rng.choice(sorted(METAL_F0))
        f0 = sh.cparam("base_color", METAL_F0[metal], "Reflectance at normal incidence (%s)" % metal)
        f82 = sh.cparam("specular_tint", (1.0, 1.0, 1.0), "Tint at 82 degrees (edge tint)")
        rough = pt.roughness(sh, rng, round(rng.uniform(0.1, 0.5), 2), allow_texture=False)
        sh.line("float a = %s * %s;" % (rough, rough))
        sh.result('microfacet_f82_tint("multi_ggx", N, normalize(dPdu), a, a, %s, %s)' % (f0, f82))
    elif variant == "multiscatter_glass":
        _declare(sh, "microfacet_multi_ggx_glass")
        c = sh.cparam("glass_color", (1.0, 1.0, 1.0), "Glass colour")
        r = sh.fparam("roughness", round(rng.uniform(0.1, 0.6), 2), "Roughness", 0.0, 1.0)
        eta = sh.fparam("ior", 1.5, "IOR", 1.0, 3.0)
        sh.line("float e = backfacing() ? 1.0 / %s : %s;" % (eta, eta))
        sh.result("microfacet_multi_ggx_glass(N, %s * %s, e, %s)" % (r, r, c))
    elif variant == "multiscatter_aniso_metal":
        _declare(sh, "microfacet_multi_ggx_aniso")
        c = sh.cparam("metal_color", METAL_F0[rng.choice(sorted(METAL_F0))], "Metal colour")
        an = sh.fparam("anisotropy", round(rng.uniform(0.3, 0.8), 2), "Anisotropy", -1.0, 1.0)
        sh.line("float a = 0.3 * 0.3;")
        sh.result("%s * microfacet_multi_ggx_aniso(N, normalize(dPdu), a * (1.0 - %s), a, color(1.0))" % (c, an))
    elif variant == "thin_glass_window":
        _declare(sh, "thin_glass")
        r = sh.fparam("roughness", 0.0, "Roughness", 0.0, 1.0)
        sh.result("thin_glass(N, normalize(dPdu), color(1.0), color(0.9, 0.95, 0.92), 1.52, %s, 0.0, 1.33)" % r)
    elif variant == "thin_subsurface_leaf":
        _declare(sh, "thin_subsurface")
        c = sh.cparam("leaf_color", (0.1, 0.35, 0.05), "Leaf colour")
        sh.result("thin_subsurface(N, normalize(dPdu), %s, 0.3, 0.4)" % c)
    elif variant == "bssrdf_skin":
        _declare(sh, "bssrdf")
        c = sh.cparam("skin_color", rng.choice([(0.8, 0.6, 0.5), (0.4, 0.25, 0.18)]), "Skin albedo")
        rad = sh.param("vector", "radius", "vector(1.0, 0.2, 0.1)", "Scattering radius per channel")
        method = rng.choice(['"burley"', '"random_walk"', '"random_walk_skin"'])
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color spec = dielectric_bsdf(N, U, color(1.0), color(0.0), 0.16, 0.16, 1.4, "ggx");')
        if rng.random() < 0.5:
            sh.result('layer(spec, bssrdf(%s, N, radius * 0.1, %s, "roughness", 0.5, "ior", 1.4, "anisotropy", 0.0))' % (method, c))
        else:
            sh.result("layer(spec, bssrdf(%s, N, radius * 0.1, %s))" % (method, c))
    elif variant == "hair_classic":
        _declare(sh, "hair_reflection", "hair_transmission")
        c = sh.cparam("hair_color", rng.choice([(0.3, 0.2, 0.1), (0.8, 0.6, 0.3)]), "Hair colour")
        ru = sh.fparam("roughness_u", 0.1, "Roughness across", 0.0, 1.0)
        rv = sh.fparam("roughness_v", 1.0, "Roughness along", 0.0, 1.0)
        sh.line("vector T = normalize(dPdu);")
        sh.result("%s * (hair_reflection(N, %s, %s, T, 0.05) + hair_transmission(N, %s, %s, T, 0.05))" % (c, ru, rv, ru, rv))
    elif variant == "hair_chiang_cycles":
        _declare(sh, "hair_chiang")
        sh.function("melanin", "color melanin(float m)\n{\n    return m * color(0.419, 0.697, 1.37);\n}")
        m = sh.fparam("melanin_amount", rng.choice([0.3, 1.0, 3.0, 8.0]), "Eumelanin concentration", 0.0, 10.0)
        sh.result("hair_chiang(N, melanin(%s), 0.3, 0.3, 0.0, 2.0, 1.55)" % m)
    elif variant == "hair_huang":
        _declare(sh, "hair_huang")
        m = sh.fparam("melanin_amount", rng.choice([0.5, 2.0]), "Eumelanin concentration", 0.0, 10.0)
        sh.result("hair_huang(N, %s * color(0.419, 0.697, 1.37), 0.3, 0.0, 1.55, 0.85, 1.0, 1.0, 1.0)" % m)
    elif variant == "volume_hg":
        _declare(sh, "henyey_greenstein", "absorption")
        c = sh.cparam("scatter_color", (0.8, 0.8, 0.8), "Scattering colour")
        d = sh.fparam("density", rng.choice([0.1, 1.0]), "Density", 0.0, 100.0)
        g = sh.fparam("anisotropy", round(rng.uniform(-0.2, 0.8), 2), "Anisotropy", -1.0, 1.0)
        sh.result("%s * %s * henyey_greenstein(%s) + %s * (color(1.0) - %s) * absorption()" % (d, c, g, d, c))
    elif variant == "volume_fournier":
        _declare(sh, "fournier_forand")
        d = sh.fparam("density", 0.5, "Density", 0.0, 100.0)
        sh.result("%s * color(0.7, 0.8, 0.75) * fournier_forand(%s, 1.1)" % (d, fnum(round(rng.uniform(0.005, 0.05), 3))))
    elif variant == "volume_mie":
        _declare(sh, "henyey_greenstein", "draine")
        d = sh.fparam("density", 1.0, "Density", 0.0, 100.0)
        sh.line("float g_hg = 0.8;")
        sh.line("closure color phase = mix(henyey_greenstein(g_hg), draine(0.6, 20.0), 0.4);")
        sh.result("%s * color(0.95) * phase" % d)
    elif variant == "volume_rayleigh":
        _declare(sh, "rayleigh", "absorption")
        d = sh.fparam("density", 0.02, "Air density", 0.0, 10.0)
        sh.result("%s * color(0.18, 0.42, 1.0) * rayleigh() + %s * color(0.01) * absorption()" % (d, d))
    elif variant == "volume_absorption":
        _declare(sh, "absorption")
        c = sh.cparam("absorb_color", (0.2, 0.5, 0.9), "Absorbed colour")
        sh.result("%s * absorption()" % c)
    else:  # "portal"
        _declare(sh, "ray_portal_bsdf")
        sh.line("vector dir = normalize(vector(0.0, 0.0, -1.0));")
        sh.result("ray_portal_bsdf(P + vector(0.0, 0.0, 10.0), dir)")
    return sh
