"""Layered and textured surfaces (tiles, wood, paint, stone) and blended materials."""

from . import patterns as pt
from .data import IOR, METALS
from .osl import Shader, col, fnum

WOOD_RINGS = """
// Growth rings around the object's Y axis, distorted by noise.
float wood_rings(point p, float ring_scale, float distortion)
{
    float r = sqrt(p[0] * p[0] + p[2] * p[2]) * ring_scale;
    r += distortion * noise("perlin", p * 2.0);
    return 0.5 + 0.5 * sin(r * 2.0 * M_PI);
}
"""

TILES = """
// Returns 1 on the tile, 0 in the grout, for square tiles of size 1/count.
float tile_mask(float s, float t, float count, float grout)
{
    float fs = fmod(s * count, 1.0);
    float ft = fmod(t * count, 1.0);
    float in_s = step(grout, fs) * step(fs, 1.0 - grout);
    float in_t = step(grout, ft) * step(ft, 1.0 - grout);
    return in_s * in_t;
}
"""


def _coat(sh, rng, normal, ior_name, rough=None):
    r = sh.fparam("coat_roughness", rough if rough is not None else round(rng.uniform(0.0, 0.2), 3), "Coat roughness", 0.0, 1.0)
    ior = sh.fparam("coat_ior", IOR[ior_name], "Coat IOR", 1.0, 3.0)
    sh.line("float coat_a = %s * %s;" % (r, r))
    sh.line('closure color coat = dielectric_bsdf(%s, normalize(dPdu), color(1.0), color(0.0), coat_a, coat_a, %s, "ggx");' % (normal, ior))
    return "coat"


def layered(rng, name, variant):
    sh = Shader(name, "surface", variant.replace("_", " ").capitalize(), rng)
    if variant == "ceramic_tile":
        sh.header.append("Glazed ceramic tiles with rough grout: tile mask, glaze coat, grout normals.")
        sh.function("tile_mask", TILES)
        count = sh.fparam("tile_count", rng.choice([4.0, 6.0, 8.0, 12.0]), "Tiles per UV unit", 1.0, 100.0)
        grout = sh.fparam("grout_width", round(rng.uniform(0.02, 0.06), 3), "Grout width in tile units", 0.0, 0.5)
        tc = pt.albedo(sh, rng, rng.choice([(0.8, 0.8, 0.75), (0.1, 0.3, 0.5), (0.6, 0.2, 0.1), (0.05, 0.05, 0.05)]), "tile_color", label="Tile colour")
        gc = sh.cparam("grout_color", (0.35, 0.33, 0.3), "Grout colour")
        sh.line("float tile = tile_mask(u, v, %s, %s);" % (count, grout))
        sh.line("normal Nt = normalize(mix(N + 0.3 * normalize(dPdv), N, tile));")
        coat = _coat(sh, rng, "Nt", "ceramic_glaze", 0.02)
        sh.line("closure color glazed = layer(%s, %s * diffuse(Nt));" % (coat, tc))
        sh.line("closure color grout_bsdf = oren_nayar_diffuse_bsdf(Nt, %s, 1.0);" % gc)
        sh.result("mix(grout_bsdf, glazed, tile)")
    elif variant == "wood_varnish":
        sh.header.append("Varnished wood: procedural growth rings, varnish coat, ring-aligned bump.")
        sh.function("wood_rings", WOOD_RINGS)
        light = sh.cparam("early_wood", rng.choice([(0.55, 0.35, 0.18), (0.7, 0.5, 0.3), (0.35, 0.2, 0.1)]), "Early-wood colour")
        dark = sh.cparam("late_wood", rng.choice([(0.25, 0.12, 0.05), (0.4, 0.25, 0.12), (0.12, 0.06, 0.03)]), "Late-wood colour")
        rs = sh.fparam("ring_scale", rng.choice([8.0, 15.0, 30.0]), "Rings per unit", 0.0, 200.0)
        dist = sh.fparam("ring_distortion", round(rng.uniform(0.2, 1.0), 2), "Ring distortion", 0.0, 5.0)
        sh.line("float ring = wood_rings(transform(\"object\", P), %s, %s);" % (rs, dist) if rng.random() < 0.3
                else "float ring = wood_rings(P, %s, %s);" % (rs, dist))
        sh.line("color wood = mix(%s, %s, smoothstep(0.3, 0.7, ring));" % (dark, light))
        sh.line("normal Nw = normalize(N + 0.05 * (ring - 0.5) * normalize(dPdu));")
        coat = _coat(sh, rng, "N", "varnish")
        sh.result("layer(%s, oren_nayar_diffuse_bsdf(Nw, wood, 0.6))" % coat)
    elif variant == "painted_metal":
        sh.header.append("Chipped paint over steel: paint layer mixed with bare metal by a wear mask.")
        pc = pt.albedo(sh, rng, rng.choice([(0.6, 0.1, 0.05), (0.1, 0.3, 0.15), (0.7, 0.6, 0.1)]), "paint_color", label="Paint colour")
        wear = sh.fparam("wear", round(rng.uniform(0.1, 0.5), 2), "Amount of chipped paint", 0.0, 1.0)
        sh.line("float chip = smoothstep(%s, %s + 0.05, 0.5 + %s);" % (wear, wear, pt.fbm_call(sh, rng, "P * 8.0")))
        Nn = pt.perturbed_normal(sh, rng, kinds=("noise", "map"))
        n, k = METALS["iron"]
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color steel = conductor_bsdf(%s, U, 0.15, 0.15, %s, %s, "ggx");' % (Nn, col(n), col(k)))
        sh.line('closure color paint = layer(dielectric_bsdf(%s, U, color(1.0), color(0.0), 0.1, 0.1, 1.5, "ggx"), %s * diffuse(%s));' % (Nn, pc, Nn))
        sh.result("mix(steel, paint, chip)")
    elif variant == "leather":
        sh.header.append("Leather: cellular grain bump, sheen and a soft dielectric finish.")
        lc = pt.albedo(sh, rng, rng.choice([(0.25, 0.12, 0.05), (0.05, 0.04, 0.03), (0.45, 0.25, 0.1)]), "leather_color", label="Leather colour")
        gs = sh.fparam("grain_scale", rng.choice([60.0, 120.0, 250.0]), "Grain cells per unit", 1.0, 1000.0)
        sh.line("vector grain = cellnoise(P * %s);" % gs)
        sh.line("normal Ng = normalize(N + 0.08 * (grain - vector(0.5)));")
        coat = _coat(sh, rng, "Ng", "lacquer", round(rng.uniform(0.3, 0.5), 2))
        sh.result("layer(%s, layer(0.3 * sheen_bsdf(Ng, color(0.4), 0.5), oren_nayar_diffuse_bsdf(Ng, %s, 0.5)))" % (coat, lc))
    elif variant == "stone":
        sh.header.append("Rough stone: textured albedo, strong bump, Oren-Nayar body.")
        sc = pt.albedo(sh, rng, rng.choice([(0.4, 0.38, 0.35), (0.3, 0.25, 0.2), (0.55, 0.5, 0.45)]), "stone_color", label="Stone colour")
        Nn = pt.perturbed_normal(sh, rng, kinds=("bumpfn", "map", "noise"))
        sig = sh.fparam("facet_roughness", round(rng.uniform(0.6, 1.0), 2), "Facet roughness", 0.0, 1.0)
        sh.result("oren_nayar_diffuse_bsdf(%s, %s, %s)" % (Nn, sc, sig))
    elif variant == "wet_asphalt":
        sh.header.append("Asphalt with puddles: a water film over rough asphalt, masked by noise.")
        ac = pt.albedo(sh, rng, (0.06, 0.06, 0.065), "asphalt_color", label="Asphalt colour")
        wet = sh.fparam("wetness", round(rng.uniform(0.2, 0.8), 2), "Puddle coverage", 0.0, 1.0)
        sh.line("float puddle = smoothstep(1.0 - %s, 1.05 - %s, 0.5 + %s);" % (wet, wet, pt.fbm_call(sh, rng, "P * 0.5")))
        Nn = pt.perturbed_normal(sh, rng, kinds=("noise", "cells"))
        sh.line("normal Nwet = normalize(mix(%s, N, puddle));" % Nn)
        sh.line("closure color dry = oren_nayar_diffuse_bsdf(%s, %s, 0.9);" % (Nn, ac))
        sh.line('closure color water_film = dielectric_bsdf(Nwet, normalize(dPdu), color(1.0), color(0.0), 0.0, 0.0, 1.333, "ggx");')
        sh.result("layer(puddle * water_film, dry)")
    elif variant == "brick":
        sh.header.append("Running-bond brick with mortar: procedural bricks, per-brick colour jitter.")
        sh.function("jitter_colour", pt.HUE_JITTER)
        bc = sh.cparam("brick_color", rng.choice([(0.45, 0.15, 0.08), (0.55, 0.35, 0.2), (0.3, 0.1, 0.06)]), "Brick colour")
        mc = sh.cparam("mortar_color", (0.5, 0.48, 0.45), "Mortar colour")
        sh.line("float row = floor(v * 16.0);")
        sh.line("float su = u * 8.0 + 0.5 * fmod(row, 2.0);")
        sh.line("float fu = su - floor(su);")
        sh.line("float fv = v * 16.0 - row;")
        sh.line("float brick = step(0.04, fu) * step(fu, 0.96) * step(0.08, fv) * step(fv, 0.92);")
        sh.line("color bcol = jitter_colour(%s, point(floor(su), row, 0.0), 0.25);" % bc)
        Nn = pt.perturbed_normal(sh, rng, kinds=("noise", "bumpfn"))
        sh.result("mix(oren_nayar_diffuse_bsdf(%s, %s, 1.0), oren_nayar_diffuse_bsdf(%s, bcol, 0.8), brick)" % (Nn, mc, Nn))
    else:  # "decal": a printed label over a plastic bottle
        sh.header.append("Label decal over coloured plastic: textured label mixed by its alpha, shared coat.")
        body = sh.cparam("body_color", rng.choice([(0.1, 0.4, 0.1), (0.6, 0.6, 0.65), (0.5, 0.05, 0.05)]), "Bottle colour")
        lab = sh.sparam("label_map", pt.tex(rng.choice(["checker", "noise_colour", "gradient"])), "Label texture")
        sh.line("color label = texture(%s, u, v);" % lab)
        sh.line("float label_alpha = step(0.2, v) * step(v, 0.6);")
        sh.line("color albedo = mix(%s, label, label_alpha);" % body)
        coat = _coat(sh, rng, "N", "polypropylene")
        sh.result("layer(%s, burley_diffuse_bsdf(N, albedo, 0.4))" % coat)
    return sh


def blend(rng, name, variant):
    """Two materials blended with mix() over closures by a mask."""
    sh = Shader(name, "surface", "%s (mixed material)" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s: two complete materials blended by mix() with a procedural or texture mask." % variant.replace("_", " "))
    if rng.random() < 0.25:
        sh.output("out")
    mask_kind = rng.choice(["noise", "texture", "height", "facing"])
    amount = sh.fparam("blend_amount", round(rng.uniform(0.2, 0.8), 2), "Coverage of the second material", 0.0, 1.0)
    if mask_kind == "noise":
        sh.line("float mask = smoothstep(1.0 - %s - 0.1, 1.0 - %s + 0.1, 0.5 + %s);" % (amount, amount, pt.fbm_call(sh, rng, "P * 3.0")))
    elif mask_kind == "texture":
        # texture()'s result type comes from the variable it initialises: keep it alone.
        sh.line('float mask_tex = texture("%s", u, v);' % pt.tex(rng.choice(["noise_grey", "gradient", "checker"])))
        sh.line("float mask = %s * mask_tex;" % amount)
    elif mask_kind == "height":
        sh.line("float mask = %s * smoothstep(-0.2, 0.6, N[1]);" % amount)
    else:
        sh.line("float mask = %s * (1.0 - abs(dot(normalize(I), N)));" % amount)
    n, k = METALS[rng.choice(["iron", "copper", "aluminium", "brass"])]
    pairs = {
        "moss_on_stone": ("oren_nayar_diffuse_bsdf(N, color(0.4, 0.38, 0.36), 0.9)",
                          "layer(0.5 * sheen_bsdf(N, color(0.2, 0.4, 0.1), 0.6), color(0.08, 0.2, 0.03) * diffuse(N))"),
        "rust_on_steel": ('conductor_bsdf(N, normalize(dPdu), 0.1, 0.1, %s, %s, "ggx")' % (col(n), col(k)),
                          "oren_nayar_diffuse_bsdf(N, color(0.35, 0.12, 0.04), 1.0)"),
        "snow_on_rock": ("oren_nayar_diffuse_bsdf(N, color(0.2, 0.2, 0.2), 0.8)",
                         "subsurface_bssrdf(N, color(0.95, 0.97, 1.0), color(2.0, 2.5, 3.0), 0.0)"),
        "dust_on_glass": ('dielectric_bsdf(N, normalize(dPdu), color(1.0), color(1.0), 0.0, 0.0, 1.5, "ggx")',
                          "burley_diffuse_bsdf(N, color(0.5, 0.45, 0.4), 1.0)"),
        "gold_leaf_on_wood": ("oren_nayar_diffuse_bsdf(N, color(0.3, 0.15, 0.06), 0.6)",
                              'conductor_bsdf(N, normalize(dPdu), 0.2, 0.2, %s, %s, "ggx")' % (col(METALS["gold"][0]), col(METALS["gold"][1]))),
        "wet_dry_soil": ("oren_nayar_diffuse_bsdf(N, color(0.3, 0.2, 0.12), 1.0)",
                         'layer(dielectric_bsdf(N, normalize(dPdu), color(1.0), color(0.0), 0.02, 0.02, 1.33, "ggx"), color(0.12, 0.08, 0.05) * diffuse(N))'),
        "frost_on_metal": ('conductor_bsdf(N, normalize(dPdu), 0.05, 0.05, %s, %s, "ggx")' % (col(n), col(k)),
                           "translucent_bsdf(N, color(0.9)) * 0.3 + 0.7 * diffuse(N)"),
        "paint_drips": ("burley_diffuse_bsdf(N, color(0.7, 0.7, 0.65), 0.5)",
                        'layer(dielectric_bsdf(N, normalize(dPdu), color(1.0), color(0.0), 0.05, 0.05, 1.5, "ggx"), oren_nayar_diffuse_bsdf(N, color(0.6, 0.05, 0.02), 0.3))'),
    }
    a, b = pairs[variant]
    sh.line("closure color first = %s;" % a)
    sh.line("closure color second = %s;" % b)
    if rng.random() < 0.3:
        sh.line("color cmask = color(mask, mask * 0.9, mask * 0.8);")
        sh.result("mix(first, second, cmask)")
    elif rng.random() < 0.5:
        sh.result("mix(first, second, mask)")
    else:
        sh.result("(1.0 - mask) * first + mask * second")
    return sh
