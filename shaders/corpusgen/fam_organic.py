"""Fabrics (sheen over diffuse), subsurface materials, hair and cut-out foliage."""

from . import patterns as pt
from .data import FABRIC_COLOURS, HAIR, IOR, SUBSURFACE
from .osl import Shader, col, fnum

WEAVE = """
// Plain weave: warp and weft threads as two offset sine ridges.
float weave(float s, float t, float threads)
{
    float warp = 0.5 + 0.5 * sin(s * threads * 2.0 * M_PI);
    float weft = 0.5 + 0.5 * sin(t * threads * 2.0 * M_PI);
    float over = step(0.5, fmod(floor(s * threads) + floor(t * threads), 2.0));
    return mix(warp, weft, over);
}
"""


def fabric(rng, name, variant):
    weave_kind = rng.choice(["velvet", "cotton", "denim", "satin", "wool", "felt", "linen", "upholstery", "voile"])
    sh = Shader(name, "surface", "%s %s fabric" % (variant.capitalize(), weave_kind), rng)
    sh.header.append("%s %s: sheen_bsdf layered over a diffuse cloth body." % (variant, weave_kind))
    base = FABRIC_COLOURS[variant]
    bc = pt.albedo(sh, rng, base, allow_texture=weave_kind in ("cotton", "upholstery", "linen", "denim"))
    if weave_kind in ("denim", "linen", "cotton", "upholstery") and rng.random() < 0.7:
        sh.function("weave", WEAVE)
        th = sh.fparam("thread_count", rng.choice([40.0, 80.0, 150.0]), "Threads per UV unit", 1.0, 1000.0)
        sh.line("float w = weave(u, v, %s);" % th)
        sh.line("color cloth = %s * mix(0.6, 1.0, w);" % bc)
        sh.line("normal Nf = normalize(N + 0.15 * (w - 0.5) * normalize(dPdu));")
        bc, Nn = "cloth", "Nf"
    else:
        Nn = pt.perturbed_normal(sh, rng, kinds=("none", "noise", "map"))
    sheen_c = tuple(min(1.0, c * 1.5 + 0.15) for c in base)
    sc = sh.cparam("sheen_color", sheen_c, "Sheen (fuzz) colour")
    sr = sh.fparam("sheen_roughness", {"velvet": 0.3, "satin": 0.15, "wool": 0.6, "felt": 0.7}.get(weave_kind, round(rng.uniform(0.3, 0.6), 2)),
                   "Sheen roughness", 0.0, 1.0)
    sw = sh.fparam("sheen_weight", round(rng.uniform(0.5, 1.0), 2), "Sheen amount", 0.0, 1.0)
    mode = ', "mode", 1' if rng.random() < 0.35 else ""
    sh.line("closure color fuzz = %s * sheen_bsdf(%s, %s, %s%s);" % (sw, Nn, sc, sr, mode))
    if rng.random() < 0.5:
        sh.line("closure color body = oren_nayar_diffuse_bsdf(%s, %s, %s);" % (Nn, bc, fnum(round(rng.uniform(0.5, 1.0), 2))))
    else:
        sh.line("closure color body = %s * diffuse(%s);" % (bc, Nn))
    if weave_kind == "satin":
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color thread_gloss = dielectric_bsdf(%s, U, color(0.6), color(0.0), 0.05, 0.4, 1.5, "ggx");' % Nn)
        sh.line("closure color body_gloss = layer(thread_gloss, body);")
        surf = "layer(fuzz, body_gloss)"
    else:
        surf = "layer(fuzz, body)"
    if weave_kind == "voile":
        tr = sh.fparam("translucency", round(rng.uniform(0.3, 0.6), 2), "Light passing through the thin cloth", 0.0, 1.0)
        surf = "(1.0 - %s) * %s + %s * translucent_bsdf(%s, %s)" % (tr, surf, tr, Nn, bc)
        surf = pt.cutout(sh, rng, "(%s)" % surf, source="stripes")
    sh.result(surf)
    return sh


def subsurface(rng, name, variant):
    alb, mfp, ior_v = SUBSURFACE[variant]
    sh = Shader(name, "surface", "%s (subsurface)" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s: subsurface_bssrdf under a dielectric specular layer." % variant.replace("_", " "))
    if rng.random() < 0.2:
        sh.output("result")
    ac = pt.albedo(sh, rng, alb, "subsurface_color", allow_texture=variant.startswith("skin") or variant == "marble",
                   label="Multiple-scattering albedo")
    if variant.startswith("skin") and rng.random() < 0.6:
        fd = sh.fparam("freckle_density", round(rng.uniform(0.02, 0.1), 3), "Fraction of freckled cells", 0.0, 1.0)
        sh.line("float freckle = step(1.0 - %s, cellnoise(P * 300.0));" % fd)
        sh.line("color skin_tone = mix(%s, %s * color(0.7, 0.5, 0.4), freckle);" % (ac, ac))
        ac = "skin_tone"
    rad = sh.param("color", "radius", col(mfp), "Mean free path per channel")
    scale = sh.fparam("radius_scale", rng.choice([0.1, 0.5, 1.0, 2.0]), "Scales the mean free path", 0.0, 100.0)
    an = sh.fparam("anisotropy", 0.0 if rng.random() < 0.6 else round(rng.uniform(-0.3, 0.8), 2), "Scattering anisotropy", -1.0, 1.0)
    kinds = ("noise", "bumpfn", "map") if variant.startswith("skin") else ("none", "none", "noise")
    Nn = pt.perturbed_normal(sh, rng, kinds=kinds)
    sr = sh.fparam("specular_roughness", {"skin_light": 0.4, "skin_medium": 0.4, "skin_dark": 0.35, "wax": 0.3,
                                          "marble": 0.1, "jade": 0.05}.get(variant, 0.25), "Specular roughness", 0.0, 1.0)
    ior = sh.fparam("ior", ior_v, "Index of refraction", 1.0, 3.0)
    sh.line("float a = %s * %s;" % (sr, sr))
    sh.line("vector U = normalize(dPdu);")
    sh.line("closure color sss = subsurface_bssrdf(%s, %s, %s * %s, %s);" % (Nn, ac, rad, scale, an))
    if rng.random() < 0.3:
        # Blend towards a plain diffuse for distant or small objects.
        dm = sh.fparam("diffuse_mix", round(rng.uniform(0.0, 0.3), 2), "Blend to an opaque diffuse", 0.0, 1.0)
        sh.line("sss = mix(sss, oren_nayar_diffuse_bsdf(%s, %s, 0.3), %s);" % (Nn, ac, dm))
    sh.line('closure color spec = dielectric_bsdf(%s, U, color(1.0), color(0.0), a, a, %s, "ggx");' % (Nn, ior))
    if variant.startswith("skin") and rng.random() < 0.5:
        # A second, sharper lobe for the oily top layer (two-lobe skin).
        ow = sh.fparam("oil_weight", round(rng.uniform(0.1, 0.4), 2), "Weight of the sharp oily lobe", 0.0, 1.0)
        sh.line('closure color oil = %s * dielectric_bsdf(%s, U, color(1.0), color(0.0), 0.02, 0.02, %s, "ggx");' % (ow, Nn, ior))
        sh.result("layer(oil, layer(spec, sss))")
    else:
        sh.result("layer(spec, sss)")
    return sh


def legacy_subsurface(rng, name, variant):
    alb, mfp, ior_v = SUBSURFACE[variant]
    sh = Shader(name, "surface", "%s with the legacy subsurface closure" % variant.replace("_", " "), rng)
    sh.header.append("%s: OSL's original subsurface(eta, g, mfp, albedo) closure with a reflection lobe." % variant.replace("_", " "))
    eta = sh.fparam("eta", ior_v, "Index of refraction", 1.0, 3.0)
    g = sh.fparam("g", 0.0, "Phase anisotropy", -1.0, 1.0)
    mf = sh.param("color", "mfp", col(mfp), "Mean free path per channel")
    ac = sh.cparam("albedo", alb, "Albedo")
    ks = sh.fparam("Ks", round(rng.uniform(0.02, 0.08), 3), "Specular weight", 0.0, 1.0)
    sh.result("subsurface(%s, %s, %s, %s) + %s * reflection(N, %s)" % (eta, g, mf, ac, ks, eta))
    return sh


MELANIN = """
// d'Eon et al. 2011 / Chiang et al. 2016: absorption from melanin concentrations.
color melanin_absorption(float eumelanin, float pheomelanin)
{
    return eumelanin * color(0.419, 0.697, 1.37) + pheomelanin * color(0.187, 0.4, 1.05);
}
"""


def hair(rng, name, variant):
    eu, pheo = HAIR[variant]
    sh = Shader(name, "surface", "%s hair (Chiang)" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s hair: chiang_hair_bsdf with melanin-derived absorption." % variant.replace("_", " "))
    sh.function("melanin_absorption", MELANIN)
    e = sh.fparam("eumelanin", eu, "Eumelanin concentration", 0.0, 10.0)
    ph = sh.fparam("pheomelanin", pheo, "Pheomelanin concentration", 0.0, 10.0)
    lr = sh.fparam("longitudinal_roughness", round(rng.uniform(0.2, 0.4), 2), "Longitudinal roughness", 0.0, 1.0)
    ar = sh.fparam("azimuthal_roughness", round(rng.uniform(0.2, 0.5), 2), "Azimuthal roughness", 0.0, 1.0)
    tilt = sh.fparam("cuticle_angle", 0.5 + round(rng.uniform(-0.05, 0.05), 3), "Cuticle tilt (0.5 = none)", 0.0, 1.0)
    if rng.random() < 0.4:
        dye = sh.cparam("dye_color", rng.choice([(1.0, 1.0, 1.0), (1.0, 0.4, 0.6), (0.4, 0.6, 1.0)]), "Dye tint on the transmission lobes")
        tt = dye
    else:
        tt = "color(1.0)"
    sh.line("vector tangent_dir = normalize(dPdu);")
    sh.line("color sigma_a = melanin_absorption(%s, %s);" % (e, ph))
    if rng.random() < 0.5:
        sh.line("float strand = cellnoise(u * 500.0);")
        sh.line("sigma_a *= mix(0.8, 1.2, strand);")
    sh.line("closure color fiber = chiang_hair_bsdf(N, tangent_dir, color(1.0), %s, %s, 1.55," % (tt, tt))
    sh.line("    %s, %s * 0.5, %s * 2.0, %s, %s, %s, %s, sigma_a);" % (lr, lr, lr, ar, ar, ar, tilt))
    if rng.random() < 0.4:
        sh.line("float tip = smoothstep(0.8, 1.0, v);")
        sh.result("(1.0 - tip) * fiber + tip * transparent()")
    else:
        sh.result("fiber")
    return sh


def foliage(rng, name, variant):
    sh = Shader(name, "surface", "%s with alpha cutout" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s: front diffuse + back translucency, cut out by an opacity mask." % variant.replace("_", " "))
    palette = {"leaf": (0.08, 0.25, 0.03), "grass_card": (0.10, 0.30, 0.05), "autumn_leaf": (0.45, 0.15, 0.02),
               "fern": (0.05, 0.20, 0.04), "paper_lantern": (0.85, 0.75, 0.55), "lace": (0.85, 0.85, 0.82),
               "chain_fence": (0.5, 0.5, 0.5), "perforated_sheet": (0.6, 0.6, 0.6)}
    base = palette[variant]
    if variant in ("chain_fence", "perforated_sheet"):
        rough = sh.fparam("roughness", round(rng.uniform(0.2, 0.5), 2), "Metal roughness", 0.0, 1.0)
        sh.line("vector U = normalize(dPdu);")
        sh.line("float a = %s * %s;" % (rough, rough))
        surf = 'conductor_bsdf(N, U, a, a, color(1.657, 0.880, 0.521), color(9.224, 6.270, 4.837), "ggx")'
        sh.result(pt.cutout(sh, rng, surf, source="stripes" if variant == "perforated_sheet" else "texture"))
        return sh
    bc = pt.albedo(sh, rng, base, allow_texture=True, label="Leaf colour")
    tc = sh.cparam("translucency_color", tuple(min(1.0, c * 1.8) for c in base), "Colour of light through the leaf")
    tw = sh.fparam("translucency", round(rng.uniform(0.2, 0.5), 2), "Share of transmitted light", 0.0, 1.0)
    Nn = pt.perturbed_normal(sh, rng, kinds=("none", "map", "noise"))
    parts = ["(1.0 - %s) * oren_nayar_diffuse_bsdf(%s, %s, 0.4)" % (tw, Nn, bc)]
    if rng.random() < 0.7 or variant == "paper_lantern":
        parts.append("%s * translucent_bsdf(%s, %s)" % (tw, Nn, tc))
    else:
        parts.append("%s * %s * translucent(%s)" % (tw, tc, Nn))
    sh.line("closure color body = %s;" % " + ".join(parts))
    if variant in ("leaf", "autumn_leaf", "fern") and rng.random() < 0.6:
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color cuticle = dielectric_bsdf(%s, U, color(1.0), color(0.0), 0.09, 0.09, 1.45, "ggx");' % Nn)
        surf = "layer(cuticle, body)"
    else:
        surf = "body"
    if rng.random() < 0.3:
        sh.line("float opacity = texture(\"%s\", u, v);" % pt.tex("mask_stripes"))
        sh.result("mix(transparent_bsdf(), %s, opacity)" % surf)
    else:
        sh.result(pt.cutout(sh, rng, surf, source=rng.choice(["texture", "noise", "texture"])))
    return sh
