"""Emitters, OSL's legacy closures, volumes and the special closures."""

from . import patterns as pt
from .data import IOR, METALS
from .osl import Shader, col, fnum


def emissive(rng, name, variant):
    sh = Shader(name, "surface", "%s emitter" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s: emission, possibly over a reflective body." % variant.replace("_", " "))
    if variant == "blackbody_lamp":
        temp = sh.fparam("temperature", rng.choice([1800.0, 2700.0, 3200.0, 4000.0, 5600.0, 6500.0]), "Colour temperature in K", 800.0, 12000.0)
        power = sh.fparam("intensity", rng.choice([1.0, 5.0, 20.0, 100.0]), "Radiance scale", 0.0, 1e5)
        sh.line("color bb = blackbody(%s);" % temp)
        sh.line("color lamp = bb / max(luminance(bb), 1e-6);")
        sh.result("%s * lamp * emission()" % power)
    elif variant == "lava":
        sh.line("float crack = 0.5 + %s;" % pt.fbm_call(sh, rng, "P * 2.0"))
        hot = sh.fparam("hot_temperature", rng.choice([1100.0, 1300.0, 1500.0]), "Temperature in the cracks (K)", 500.0, 3000.0)
        glow = sh.fparam("glow", round(rng.uniform(2.0, 20.0), 1), "Glow intensity", 0.0, 1000.0)
        sh.line("float heat = smoothstep(0.55, 0.75, crack);")
        sh.line("color ember = blackbody(%s);" % hot)
        sh.line("closure color crust = oren_nayar_diffuse_bsdf(N, color(0.03, 0.025, 0.02), 1.0);")
        sh.result("(1.0 - heat) * crust + heat * uniform_edf(%s * ember / max(luminance(ember), 1e-6))" % glow)
    elif variant == "screen":
        lum = sh.fparam("luminance", round(rng.uniform(0.3, 3.0), 2), "Screen brightness", 0.0, 100.0)
        img = sh.sparam("image", pt.tex(rng.choice(["checker", "noise_colour", "gradient"])), "Displayed image")
        sh.line("color pixel = texture(%s, u, v);" % img)
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color glass_front = dielectric_bsdf(N, U, color(1.0), color(0.0), 0.01, 0.01, 1.5, "ggx");')
        sh.result("layer(glass_front, uniform_edf(%s * pixel))" % lum)
    elif variant == "neon":
        c = sh.cparam("tube_color", rng.choice([(1.0, 0.1, 0.3), (0.1, 0.6, 1.0), (1.0, 0.4, 0.05), (0.2, 1.0, 0.3)]), "Gas colour")
        inten = sh.fparam("intensity", round(rng.uniform(5.0, 40.0), 1), "Radiance", 0.0, 1e4)
        sh.line("float rim = pow(abs(dot(normalize(I), N)), 0.5);")
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color tube = dielectric_bsdf(N, U, color(1.0), color(1.0), 0.0, 0.0, 1.5, "ggx");')
        sh.result("tube + %s * rim * %s * emission()" % (inten, c))
    elif variant == "led_panel":
        c = sh.cparam("led_color", (1.0, 0.95, 0.9), "LED colour")
        inten = sh.fparam("intensity", rng.choice([2.0, 10.0, 50.0]), "Radiance", 0.0, 1e4)
        n = sh.fparam("led_count", rng.choice([8.0, 16.0, 32.0]), "LEDs per UV unit", 1.0, 256.0)
        sh.line("float du = fmod(u * %s, 1.0) - 0.5;" % n)
        sh.line("float dv = fmod(v * %s, 1.0) - 0.5;" % n)
        sh.line("float led = 1.0 - smoothstep(0.15, 0.25, sqrt(du * du + dv * dv));")
        sh.result("%s * led * %s * emission() + (1.0 - led) * 0.05 * diffuse(N)" % (inten, c))
    elif variant == "glow_sign":
        c = sh.cparam("sign_color", rng.choice([(1.0, 0.2, 0.1), (0.2, 0.5, 1.0)]), "Sign colour")
        sh.line('float letters = texture("%s", u, v);' % pt.tex("mask_stripes"))
        body = "oren_nayar_diffuse_bsdf(N, color(0.1), 0.5)"
        sh.result(pt.cutout(sh, rng, "(%s + letters * uniform_edf(%s * 4.0))" % (body, c), source="param"))
    else:  # "lightbulb" filament glass
        temp = sh.fparam("filament_temperature", rng.choice([2400.0, 2700.0, 3000.0]), "Filament temperature (K)", 1000.0, 4000.0)
        sh.line("color filament = blackbody(%s);" % temp)
        sh.line("vector U = normalize(dPdu);")
        sh.line('closure color bulb = dielectric_bsdf(N, U, color(1.0), color(1.0), 0.0, 0.0, 1.5, "ggx");')
        glow = (1.0, round(rng.uniform(0.7, 0.9), 2), round(rng.uniform(0.4, 0.6), 2))
        sh.result(pt.add_emission(sh, rng, "bulb", glow, round(rng.uniform(0.5, 3.0), 2)) + " + 0.1 * filament * emission()")
    return sh


def legacy(rng, name, variant):
    """The closures of OSL's original spec, written like 2010-era shaders."""
    sh = Shader(name, rng.choice(["surface", "surface", "shader"]), "Legacy %s material" % variant.replace("_", " "), rng)
    sh.header.append("Legacy OSL closures: %s." % variant.replace("_", " "))
    kd = sh.fparam("Kd", round(rng.uniform(0.5, 1.0), 2), "Diffuse weight", 0.0, 1.0)
    cs = pt.albedo(sh, rng, rng.choice([(0.8, 0.8, 0.8), (0.7, 0.3, 0.2), (0.2, 0.4, 0.7), (0.5, 0.5, 0.3)]), "Cs", label="Base colour")
    Nn = pt.perturbed_normal(sh, rng, kinds=("none", "none", "noise", "bumpfn"))
    if variant == "matte":
        sh.result("%s * %s * diffuse(%s)" % (kd, cs, Nn))
    elif variant == "rough_matte":
        sig = sh.fparam("sigma", round(rng.uniform(0.2, 0.8), 2), "Oren-Nayar facet slope deviation", 0.0, 1.0)
        sh.result("%s * %s * oren_nayar(%s, %s)" % (kd, cs, Nn, sig))
    elif variant == "plastic_phong":
        ks = sh.fparam("Ks", round(rng.uniform(0.1, 0.5), 2), "Specular weight", 0.0, 1.0)
        ex = sh.fparam("exponent", rng.choice([10.0, 40.0, 100.0, 500.0]), "Phong exponent", 1.0, 10000.0)
        sh.result("%s * %s * diffuse(%s) + %s * phong(%s, %s)" % (kd, cs, Nn, ks, Nn, ex))
    elif variant == "ward_brushed":
        ks = sh.fparam("Ks", round(rng.uniform(0.3, 1.0), 2), "Specular weight", 0.0, 1.0)
        ax = sh.fparam("ax", round(rng.uniform(0.02, 0.1), 3), "Roughness along the brushing", 0.0, 1.0)
        ay = sh.fparam("ay", round(rng.uniform(0.2, 0.5), 3), "Roughness across the brushing", 0.0, 1.0)
        sh.result("%s * %s * %s * diffuse(%s) + %s * ward(%s, normalize(dPdu), %s, %s)" % (fnum(0.1), kd, cs, Nn, ks, Nn, ax, ay))
    elif variant == "microfacet_glossy":
        ks = sh.fparam("Ks", round(rng.uniform(0.3, 1.0), 2), "Specular weight", 0.0, 1.0)
        al = sh.fparam("alpha", round(rng.uniform(0.02, 0.4), 3), "Microfacet alpha", 0.0, 1.0)
        eta = sh.fparam("eta", rng.choice([1.45, 1.5, 1.6]), "IOR", 1.0, 3.0)
        d = rng.choice(['"ggx"', '"beckmann"', '"default"'])
        if rng.random() < 0.5:
            sh.result("%s * %s * diffuse(%s) + %s * microfacet(%s, %s, %s, %s, 0)" % (kd, cs, Nn, ks, d, Nn, al, eta))
        else:
            sh.line("vector U = normalize(dPdu);")
            sh.result("%s * %s * diffuse(%s) + %s * microfacet(%s, %s, U, %s, %s * 0.5, %s, 0)" % (kd, cs, Nn, ks, d, Nn, al, al, eta))
    elif variant == "microfacet_glass":
        al = sh.fparam("alpha", round(rng.uniform(0.0, 0.2), 3), "Microfacet alpha", 0.0, 1.0)
        eta = sh.fparam("eta", rng.choice([1.33, 1.5, 1.52]), "IOR", 1.0, 3.0)
        sh.line("float e = backfacing() ? 1.0 / %s : %s;" % (eta, eta))
        if rng.random() < 0.5:
            sh.result('%s * (microfacet("ggx", %s, %s, e, 0) + microfacet("ggx", %s, %s, e, 1))' % (cs, Nn, al, Nn, al))
        else:
            sh.line("vector U = normalize(dPdu);")
            sh.result('%s * (microfacet("ggx", %s, U, %s, %s, e, 0) + microfacet("ggx", %s, U, %s, %s, e, 1))' % (cs, Nn, al, al, Nn, al, al))
    elif variant == "mirror":
        kr = sh.fparam("Kr", round(rng.uniform(0.7, 1.0), 2), "Reflection weight", 0.0, 1.0)
        if rng.random() < 0.5:
            sh.result("%s * %s * reflection(%s)" % (kr, cs, Nn))
        else:
            eta = sh.fparam("eta", rng.choice([1.5, 2.0, 10.0]), "Fresnel IOR", 0.0, 100.0)
            sh.result("%s * %s * reflection(%s, %s)" % (kr, cs, Nn, eta))
    elif variant == "glass":
        eta = sh.fparam("eta", rng.choice([1.33, 1.45, 1.5, 1.6]), "IOR", 1.0, 3.0)
        tir = sh.iparam("TIR", rng.choice([0, 1]), "Enable total internal reflection", widget="checkBox")
        sh.open("if (backfacing())")
        sh.line("Ci = %s * refraction(%s, 1.0 / %s);" % (cs, Nn, eta))
        sh.line("if (%s)" % tir)
        sh.line("    Ci += reflection(%s, 1.0 / %s);" % (Nn, eta))
        sh.close()
        sh.open("else")
        sh.line("Ci = reflection(%s, %s) + %s * refraction(%s, %s);" % (Nn, eta, cs, Nn, eta))
        sh.close()
        if sh.kind == "shader":
            sh.kind = "surface"
    elif variant == "paper":
        tr = sh.fparam("Kt", round(rng.uniform(0.2, 0.5), 2), "Translucency weight", 0.0, 1.0)
        sh.result("%s * %s * diffuse(%s) + %s * %s * translucent(%s)" % (kd, cs, Nn, tr, cs, Nn))
    elif variant == "uber":
        ks = sh.fparam("Ks", round(rng.uniform(0.1, 0.5), 2), "Specular weight", 0.0, 1.0)
        ex = sh.fparam("exponent", rng.choice([20.0, 80.0]), "Phong exponent", 1.0, 10000.0)
        kr = sh.fparam("Kr", round(rng.uniform(0.0, 0.2), 2), "Mirror weight", 0.0, 1.0)
        use_on = sh.iparam("use_oren_nayar", rng.choice([0, 1]), "Rough diffuse", widget="checkBox")
        sh.line("closure color diff = %s ? oren_nayar(%s, 0.5) : diffuse(%s);" % (use_on, Nn, Nn))
        sh.line("closure color spec = %s * phong(%s, %s);" % (ks, Nn, ex))
        sh.function("schlick_weight", pt.SCHLICK_WEIGHT)
        sh.open("if (%s > 0.0)" % kr)
        sh.comment("Schlick-Fresnel weighted mirror, the 2010-era way.")
        sh.line("float fr = 0.04 + 0.96 * schlick_weight(abs(dot(normalize(I), %s)));" % Nn)
        sh.line("spec += %s * fr * reflection(%s, 1.5);" % (kr, Nn))
        sh.close()
        sh.result("%s * %s * diff + spec" % (kd, cs))
    else:  # "screen_door": legacy transparency
        op = sh.fparam("opacity", round(rng.uniform(0.3, 0.8), 2), "Opacity", 0.0, 1.0)
        sh.result("%s * %s * %s * diffuse(%s) + (1.0 - %s) * transparent()" % (op, kd, cs, Nn, op))
    return sh


def volume(rng, name, variant):
    kind = "volume" if variant in ("fog", "smoke", "cloud", "ink_cloud") else "surface"
    sh = Shader(name, kind, "%s medium" % variant.replace("_", " ").capitalize(), rng)
    sh.header.append("%s: a participating medium (%s shader)." % (variant.replace("_", " "), kind))
    if variant in ("fog", "cloud"):
        alb = sh.cparam("albedo", (0.95, 0.95, 0.95) if variant == "cloud" else (0.8, 0.82, 0.85), "Single-scattering albedo")
        dens = sh.fparam("density", rng.choice([0.05, 0.2, 1.0, 5.0]), "Extinction per unit length", 0.0, 1000.0)
        g = sh.fparam("anisotropy", 0.85 if variant == "cloud" else round(rng.uniform(0.0, 0.5), 2), "Forward scattering", -1.0, 1.0)
        if variant == "cloud":
            sh.line("float d = %s * smoothstep(0.3, 0.6, 0.5 + %s);" % (dens, pt.fbm_call(sh, rng, "P * 0.8")))
            sh.result("anisotropic_vdf(%s, color(d), %s)" % (alb, g))
        else:
            sh.result("anisotropic_vdf(%s, color(%s), %s)" % (alb, dens, g))
    elif variant in ("smoke", "ink_cloud"):
        c = sh.cparam("smoke_color", (0.2, 0.2, 0.22) if variant == "smoke" else (0.02, 0.02, 0.1), "Smoke colour")
        dens = sh.fparam("density", rng.choice([0.5, 2.0, 10.0]), "Density", 0.0, 1000.0)
        sh.line("float puff = max(0.0, %s);" % pt.fbm_call(sh, rng, "P * 2.0"))
        sh.result("anisotropic_vdf(%s, %s * puff * color(1.0), 0.0)" % (c, dens))
    elif variant == "murky_water":
        sh.line("vector U = normalize(dPdu);")
        alb = sh.cparam("silt_albedo", tuple(round(rng.uniform(0.3, 0.6), 2) for _ in range(3)), "Albedo of the suspended silt")
        tc = sh.cparam("water_color", (round(rng.uniform(0.2, 0.4), 2), round(rng.uniform(0.4, 0.6), 2), round(rng.uniform(0.3, 0.45), 2)), "Colour after transmission_depth")
        sh.result('dielectric_bsdf(N, U, color(1.0), color(1.0), 0.0, 0.0, 1.333, "ggx") + medium_vdf(%s, %s, %s, 0.3, 1.333, 1)'
                  % (alb, fnum(rng.choice([0.2, 0.5, 1.0])), tc))
    else:  # "boundary": a null surface around a medium, as in the OSL testsuite
        alb = sh.cparam("albedo", tuple(round(rng.uniform(0.5, 0.9), 2) for _ in range(3)), "Scattering colour")
        ext = sh.cparam("extinction", (round(rng.uniform(0.3, 0.7), 2),) * 3, "Transmission colour")
        sh.result("transparent() + medium_vdf(%s, 1.0, %s, 0.0, 1.0, 0)" % (alb, ext))
    return sh


def special(rng, name, variant):
    if variant == "environment":
        sh = Shader(name, "shader", "Gradient sky environment", rng)
        sh.header.append("Gradient sky: background() weighted by a procedural sky colour (environment shader).")
        zen = sh.cparam("zenith_color", (0.1, 0.25, 0.6), "Sky colour straight up")
        hor = sh.cparam("horizon_color", (0.7, 0.8, 0.9), "Sky colour at the horizon")
        inten = sh.fparam("intensity", rng.choice([0.5, 1.0, 2.0]), "Sky brightness", 0.0, 100.0)
        sh.line("vector dir = normalize(I);")
        sh.line("float h = clamp(dir[1], 0.0, 1.0);")
        sh.result("%s * mix(%s, %s, pow(h, 0.5)) * background()" % (inten, hor, zen))
    elif variant == "env_texture":
        sh = Shader(name, "shader", "Textured environment", rng)
        sh.header.append("Lat-long environment lookup by direction; background() closure.")
        inten = sh.fparam("intensity", round(rng.uniform(0.5, 4.0), 2), "Environment brightness", 0.0, 100.0)
        rot = sh.fparam("rotation", rng.choice([0.0, 0.25, 0.5]), "Rotation around +Y in turns", 0.0, 1.0)
        sh.line("vector dir = normalize(I);")
        sh.line("float s = fmod(0.5 + atan2(dir[0], -dir[2]) / (2.0 * M_PI) + %s, 1.0);" % rot)
        sh.line("float t = acos(clamp(dir[1], -1.0, 1.0)) / M_PI;")
        sh.line('color sky = texture("%s", s, t);' % pt.tex(rng.choice(["gradient", "noise_colour"])))
        sh.result("%s * sky * background()" % inten)
    elif variant == "shadow_catcher":
        sh = Shader(name, "surface", "Holdout shadow catcher", rng)
        sh.header.append("Shadow catcher: holdout() for the alpha, a diffuse for the shadows.")
        amt = sh.fparam("holdout_amount", 1.0, "How much of the surface is held out", 0.0, 1.0)
        tint = sh.cparam("shadow_tint", (round(rng.uniform(0.3, 0.8), 2),) * 3, "Albedo that receives the shadows")
        sh.result("%s * holdout() + %s * diffuse(N)" % (amt, tint))
    elif variant == "matte_object":
        sh = Shader(name, "surface", "Matte (holdout) object", rng)
        sh.header.append("A holdout object that only cuts alpha, with an optional faint reflection.")
        kr = sh.fparam("reflection_weight", round(rng.uniform(0.0, 0.1), 3), "Reflections kept on the matte", 0.0, 1.0)
        sh.result("holdout() + %s * reflection(N, 1.5)" % kr)
    elif variant == "aov_debug":
        sh = Shader(name, "surface", "Diffuse with debug AOV closures", rng)
        sh.header.append("A diffuse material that also writes debug() closures for AOVs.")
        c = pt.albedo(sh, rng, (0.6, 0.5, 0.4), "Cs", label="Base colour")
        sh.result('%s * diffuse(N) + %s * debug("albedo") + color(N) * debug("normal")' % (c, c))
    elif variant == "transparent_bsdf":
        sh = Shader(name, "surface", "Clear plastic film", rng)
        sh.header.append("Cling film: mostly transparent_bsdf with a faint dielectric reflection.")
        t = sh.fparam("transmission", round(rng.uniform(0.85, 0.98), 2), "Straight-through transmission", 0.0, 1.0)
        sh.line("vector U = normalize(dPdu);")
        sh.result('%s * transparent_bsdf() + (1.0 - %s) * dielectric_bsdf(N, U, color(1.0), color(0.0), 0.05, 0.05, 1.5, "ggx")' % (t, t))
    else:  # "label_aov": emission with a label keyword, the LPE way
        sh = Shader(name, "surface", "Labelled lobes for light path expressions", rng)
        sh.header.append("Lobes carrying \"label\" keywords for LPE-driven AOVs.")
        c = sh.cparam("Cs", tuple(round(rng.uniform(0.2, 0.8), 2) for _ in range(3)), "Base colour")
        r = sh.fparam("coat_roughness", round(rng.uniform(0.05, 0.4), 2), "Coat roughness", 0.0, 1.0)
        sh.line("vector U = normalize(dPdu);")
        sh.line("float a = %s * %s;" % (r, r))
        sh.result('oren_nayar_diffuse_bsdf(N, %s, 0.5, "label", "base") + dielectric_bsdf(N, U, color(1.0), color(0.0), a, a, 1.5, "ggx", "label", "coat")' % c)
    return sh
