<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_glass": a smooth `dielectric` sphere (ior 1.5) filled with a
  chromatic scattering medium (a nested `<medium name="interior">`: `homogeneous` with RGB
  sigma_t (0.16, 0.4, 1) × `scale` 6 (Mitsuba refuses an `rgb` sigma_t outside [0, 1]) and RGB albedo, `hg` phase function g = 0.6, `sample_emitters` false, as Mitsuba
  advises inside a dielectric: shadow rays cannot leave it), on a diffuse floor under the
  `envmap` sky (assets/sky.exr, importance-sampled). volpathmis (spectral MIS over the RGB
  channels), max_depth -1 (Russian roulette only).
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpathmis">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0, 1.2, 3.0" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="40"/>
            <integer name="height" value="40"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/sky.exr"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.6, 0.6"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="0" y="0.6" z="0"/>
        <float name="radius" value="0.6"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1.0"/>
        </bsdf>
        <medium type="homogeneous" name="interior">
            <rgb name="sigma_t" value="0.16, 0.4, 1.0"/>
            <float name="scale" value="6"/>
            <rgb name="albedo" value="0.95, 0.85, 0.6"/>
            <boolean name="sample_emitters" value="false"/>
            <phase type="hg">
                <float name="g" value="0.6"/>
            </phase>
        </medium>
    </shape>
</scene>
