"""Plastics (dielectric over diffuse), glasses and liquids (dielectric + medium)."""

from . import patterns as pt
from .data import IOR, LIQUIDS, PLASTIC_COLOURS
from .osl import Shader, col, fnum


def _diffuse_base(sh, rng, normal, albedo_expr, rough="0.5"):
    kind = rng.choice(["diffuse", "oren_nayar_diffuse_bsdf", "burley_diffuse_bsdf", "oren_nayar_diffuse_bsdf"])
    if kind == "diffuse":
        return "%s * diffuse(%s)" % (albedo_expr, normal)
    if kind == "oren_nayar_diffuse_bsdf" and rng.random() < 0.3:
        return '%s(%s, %s, %s, "energy_compensation", 1)' % (kind, normal, albedo_expr, rough)
    return "%s(%s, %s, %s)" % (kind, normal, albedo_expr, rough)


def plastic(rng, name, variant):
    finish = rng.choice(["glossy", "satin", "matte", "textured", "speckled", "soft_touch", "translucent"])
    kind = rng.choice(["abs", "pvc", "polypropylene", "acrylic", "polycarbonate"])
    sh = Shader(name, "surface", "%s %s %s plastic" % (finish.replace("_", " ").capitalize(), variant, kind), rng)
    sh.header.append("%s %s plastic (%s): a dielectric coat layered over a diffuse body." % (finish.replace("_", " "), variant, kind))
    if rng.random() < 0.2:
        sh.output("bsdf")

    base = PLASTIC_COLOURS[variant]
    if finish == "speckled":
        bc = sh.cparam("base_color", base, "Body colour")
        sc = sh.cparam("speckle_color", rng.choice([(0.9, 0.9, 0.9), (0.05, 0.05, 0.05), (0.8, 0.6, 0.1)]), "Speckle colour")
        dens = sh.fparam("speckle_density", round(rng.uniform(0.02, 0.15), 3), "Fraction of speckled cells", 0.0, 1.0)
        sh.line("float speck = step(1.0 - %s, cellnoise(P * %s));" % (dens, fnum(rng.choice([200.0, 500.0]))))
        sh.line("color speckled = mix(%s, %s, speck);" % (bc, sc))
        bc = "speckled"
    else:
        bc = pt.albedo(sh, rng, base, allow_texture=finish in ("textured", "satin", "glossy"))
    Nn = pt.perturbed_normal(sh, rng, kinds=("map", "noise", "bumpfn") if finish == "textured" else ("none", "none", "noise"))
    spec_rough = {"glossy": 0.05, "satin": 0.25, "matte": 0.55, "textured": 0.35, "speckled": 0.2,
                  "soft_touch": 0.6, "translucent": 0.15}[finish]
    rough = pt.roughness(sh, rng, round(spec_rough + rng.uniform(0.0, 0.08), 3), allow_texture=finish != "glossy")
    ior = sh.fparam("ior", IOR[kind], "Index of refraction of the resin", 1.0, 3.0)
    st = sh.cparam("specular_color", (1.0, 1.0, 1.0), "Specular tint")
    sh.line("float alpha = %s;" % pt.alpha_of(sh, rng, rough))
    U = "U"
    sh.line("vector U = normalize(cross(%s, dPdv));" % Nn)
    sh.line('closure color coat = dielectric_bsdf(%s, %s, %s, color(0.0), alpha, alpha, %s, "ggx");' % (Nn, U, st, ior))
    body = _diffuse_base(sh, rng, Nn, bc, fnum(round(rng.uniform(0.2, 0.9), 2)))
    if finish == "soft_touch":
        sr = sh.fparam("sheen_roughness", 0.6, "Velvety sheen roughness", 0.0, 1.0)
        sh.line("closure color body = layer(sheen_bsdf(%s, color(0.2), %s), %s);" % (Nn, sr, body))
    elif finish == "translucent":
        tr = sh.fparam("translucency", round(rng.uniform(0.2, 0.5), 2), "Light let through the thin wall", 0.0, 1.0)
        sh.line("closure color body = (1.0 - %s) * %s + %s * translucent_bsdf(%s, %s);" % (tr, body, tr, Nn, bc))
    else:
        sh.line("closure color body = %s;" % body)
    result = "layer(coat, body)"
    if rng.random() < 0.1:
        result = pt.cutout(sh, rng, result, source="stripes")
    sh.result(result)
    return sh


GLASS_TINTS = {
    "clear": (1.0, 1.0, 1.0),
    "bottle_green": (0.35, 0.75, 0.35),
    "amber": (0.85, 0.50, 0.15),
    "cobalt": (0.25, 0.35, 0.90),
    "smoke": (0.45, 0.45, 0.45),
    "rose": (0.95, 0.65, 0.70),
}


def glass(rng, name, variant):
    material = rng.choice(["crown_glass", "flint_glass", "borosilicate", "quartz", "acrylic", "sapphire", "diamond"])
    sh = Shader(name, "surface", "%s %s (%s)" % (variant.replace("_", " ").capitalize(), "glass", material), rng)
    sh.header.append("%s glass: a transmissive dielectric_bsdf with an interior medium_vdf (%s)." % (variant.replace("_", " "), material))
    tint = GLASS_TINTS.get(variant, GLASS_TINTS[rng.choice(sorted(GLASS_TINTS))])
    ior = sh.fparam("ior", IOR[material], "Index of refraction", 1.0, 3.0)
    ct = sh.cparam("transmission_color", tint, "Colour of light after one unit of travel")
    cr = sh.cparam("reflection_color", (1.0, 1.0, 1.0), "Reflection tint")
    depth = sh.fparam("transmission_depth", rng.choice([0.5, 1.0, 2.0, 5.0]), "Distance at which the colour is reached", 0.0, 100.0)
    base_rough = {"frosted": 0.35, "etched": 0.2}.get(variant, 0.0)
    rough = pt.roughness(sh, rng, round(base_rough + rng.uniform(0.0, 0.03), 3), allow_texture=variant in ("frosted", "etched"))
    if variant == "ice":
        Nn = pt.perturbed_normal(sh, rng, kinds=("noise", "bumpfn"))
    elif variant == "hammered":
        Nn = pt.perturbed_normal(sh, rng, kinds=("cells",))
    else:
        Nn = pt.perturbed_normal(sh, rng, kinds=("none", "none", "none", "noise"))
    U = pt.tangent(sh, rng, Nn)
    sh.line("float a = %s;" % pt.alpha_of(sh, rng, rough))
    dist = rng.choice(['"ggx"', '"ggx"', '"ggx"', '"beckmann"'])
    # Thin-walled glass (a pane, a bulb) has no interior: the tint goes on the
    # transmission itself. A solid piece tints through its interior medium.
    thin = rng.random() < 0.15
    tt = ct if thin else "color(1.0)"
    film = ""
    if variant == "coated":
        th = sh.fparam("coating_thickness", rng.choice([120.0, 250.0, 400.0]), "Anti-reflection coating in nm", 0.0, 2000.0)
        film = ', "thinfilm_thickness", %s, "thinfilm_ior", 1.38' % th
    if variant == "etched":
        # An acid-etched pattern: rough where the mask is set, clear elsewhere.
        sh.line('float etch = texture("%s", u * 4.0, v * 4.0);' % pt.tex("checker"))
        sh.line("closure color clear_part = dielectric_bsdf(%s, %s, %s, %s, 0.0, 0.0, %s, %s);" % (Nn, U, cr, tt, ior, dist))
        sh.line("closure color rough_part = dielectric_bsdf(%s, %s, %s, %s, a + 0.1, a + 0.1, %s, %s);" % (Nn, U, cr, tt, ior, dist))
        surf = "mix(clear_part, rough_part, etch)"
    else:
        surf = "dielectric_bsdf(%s, %s, %s, %s, a, a, %s, %s%s)" % (Nn, U, cr, tt, ior, dist, film)
    if thin:
        sh.result(surf)
    else:
        prio = "0" if rng.random() < 0.6 else "1"
        sh.line("closure color interior = medium_vdf(color(0.0), %s, %s, 0.0, %s, %s);" % (depth, ct, ior, prio))
        sh.result("%s + interior" % surf)
    return sh


def liquid(rng, name, variant):
    ior_v, trans, depth, scat, g = LIQUIDS[variant]
    sh = Shader(name, "surface", "%s (liquid)" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s: smooth dielectric interface with a participating medium inside." % variant.replace("_", " "))
    ior = sh.fparam("ior", ior_v, "Index of refraction", 1.0, 2.0)
    tc = sh.cparam("transmission_color", trans, "Transmitted colour at the transmission depth")
    td = sh.fparam("transmission_depth", depth, "Depth at which transmission_color is reached", 0.0, 100.0)
    if rng.random() < 0.6:
        amp = sh.fparam("ripple_amount", round(rng.uniform(0.01, 0.08), 3), "Surface ripple strength", 0.0, 1.0)
        fr = sh.fparam("ripple_frequency", rng.choice([4.0, 10.0, 25.0]), "Ripple frequency", 0.0, 100.0)
        if rng.random() < 0.3:
            sh.line("vector ripple = snoise(P * %s + vector(0.0, 0.0, time));" % fr)
        else:
            sh.line("vector ripple = snoise(P * %s);" % fr)
        sh.line("normal Nw = normalize(N + %s * ripple);" % amp)
        Nn = "Nw"
    else:
        Nn = "N"
    rough = sh.fparam("roughness", 0.0 if rng.random() < 0.6 else round(rng.uniform(0.01, 0.05), 3), "Interface roughness", 0.0, 1.0)
    sh.line("float a = %s * %s;" % (rough, rough))
    sh.line("vector U = normalize(dPdu);")
    surface = 'dielectric_bsdf(%s, U, color(1.0), color(1.0), a, a, %s, "ggx")' % (Nn, ior)
    prio = "1" if rng.random() < 0.5 else "0"
    if max(scat) > 0.0:
        alb = sh.cparam("scatter_albedo", scat, "Single-scattering albedo of the medium")
        an = sh.fparam("anisotropy", g, "Phase function anisotropy", -1.0, 1.0)
        if rng.random() < 0.5:
            sh.result("%s + medium_vdf(%s, %s, %s, %s, %s, %s)" % (surface, alb, td, tc, an, ior, prio))
        else:
            # Same medium expressed as extinction and scattering (MaterialX's anisotropic_vdf).
            sh.line("color sigma_t = -log(max(%s, color(1e-4))) / max(%s, 1e-4);" % (tc, td))
            sh.result("%s + anisotropic_vdf(%s, sigma_t, %s)" % (surface, alb, an))
    else:
        sh.result("%s + medium_vdf(color(0.0), %s, %s, 0.0, %s, %s)" % (surface, td, tc, ior, prio))
    return sh
