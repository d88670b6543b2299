<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "hair": round linear curves (`linearcurve`, assets/hair_curves.txt, made by
  scripts/make_references.py) with the `hair` BSDF (Chiang et al.) and a diffuse one. Two
  curve shapes read the same file: one under the default (brown) hair and its to_world, the
  other (moved by to_world; radii unchanged by it) under a lighter hair given by sigma_a ×
  scale with other roughnesses and tilt; and three thick diffuse strands (assets/strands.txt). Rectangle area light
  and a dim constant sky (light passing through the fibres, the TT lobe); diffuse floor. Path
  tracer, max_depth 8.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="38"/>
        <transform name="to_world">
            <lookat origin="0.1, 0.9, 2.6" target="0, 0.3, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="32"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.15, 0.17, 0.2"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5, 0.5, 1"/>
            <lookat origin="0.6, 1.8, 1.0" target="0, 0.2, 0" up="0, 1, 0"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="7, 6.5, 6"/>
        </emitter>
    </shape>

    <!-- floor: y = 0 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.5, 0.45"/>
        </bsdf>
    </shape>

    <!-- the lock, default hair (eumelanin 1.3, pheomelanin 0.2) -->
    <shape type="linearcurve">
        <string name="filename" value="assets/hair_curves.txt"/>
        <transform name="to_world">
            <translate value="0, 0.1, 0.1"/>
        </transform>
        <bsdf type="hair"/>
    </shape>

    <!-- the same file moved back and up, lighter hair by absorption -->
    <shape type="linearcurve">
        <string name="filename" value="assets/hair_curves.txt"/>
        <transform name="to_world">
            <rotate y="1" angle="20"/>
            <translate value="0.1, 0.45, -0.5"/>
        </transform>
        <bsdf type="hair">
            <rgb name="sigma_a" value="0.8, 1.2, 2.4"/>
            <float name="scale" value="1.5"/>
            <float name="longitudinal_roughness" value="0.4"/>
            <float name="azimuthal_roughness" value="0.5"/>
            <float name="scale_tilt" value="3"/>
            <float name="int_ior" value="1.6"/>
        </bsdf>
    </shape>

    <!-- three thick arched strands, diffuse -->
    <shape type="linearcurve">
        <string name="filename" value="assets/strands.txt"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.3, 0.2"/>
        </bsdf>
    </shape>
</scene>
