<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "envmap_mis": the EXR sky assets/sky.exr as an `envmap` with
  `mis_compensation` (light samples only where the luminance exceeds its mean: the warm
  glow; the rest of the sky is left to the BSDF samples MIS combines with them), `scale`
  1.3 and a rotated `to_world`, over a diffuse floor, a GGX `roughconductor` (Al) sphere and
  a diffuse sphere. Path tracer, max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0.4, 1.3, 3.6" target="0, 0.45, 0" up="0, 1, 0"/>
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

    <emitter type="envmap">
        <string name="filename" value="assets/sky.exr"/>
        <float name="scale" value="1.3"/>
        <boolean name="mis_compensation" value="true"/>
        <transform name="to_world">
            <rotate y="1" angle="-70"/>
        </transform>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 4, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.5, 0.45"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.45" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="material" value="Al"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.12"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.65" y="0.35" z="0.35"/>
        <float name="radius" value="0.35"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.8, 0.8"/>
        </bsdf>
    </shape>
</scene>
