<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "projector": a `projector` emitter (Dirac position) casting the 8×6
  float EXR slide assets/slide.exr (`bitmap` with `filter_type` nearest: crisp texels; its
  aspect 4/3 shapes the frustum, `fov` 22 along y) × `scale` 16 obliquely onto a diffuse
  floor and back wall; a roughplastic sphere in the beam casts a sharp shadow of the slide;
  a dim `constant` sky lights the rest. Path tracer, max_depth 3: the projected pattern is
  lit only by next-event estimation (a Dirac light), its bounce light tints the scene.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="3"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world">
            <lookat origin="0, 1.6, 5" target="0, 0.7, 0" up="0, 1, 0"/>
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

    <emitter type="projector">
        <texture type="bitmap" name="irradiance">
            <string name="filename" value="assets/slide.exr"/>
            <string name="filter_type" value="nearest"/>
        </texture>
        <float name="scale" value="16"/>
        <float name="fov" value="22"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="2.2, 2.6, 3.2" target="-0.4, 0.5, -1.5" up="0, 1, 0"/>
        </transform>
    </emitter>
    <emitter type="constant">
        <rgb name="radiance" value="0.04, 0.05, 0.07"/>
    </emitter>

    <!-- floor: y = 0 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 4, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.6, 0.6"/>
        </bsdf>
    </shape>
    <!-- back wall: z = -1.5, facing +z -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 3, 1"/>
            <translate x="0" y="1.5" z="-1.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.7, 0.65"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.35" y="0.55" z="-0.2"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughplastic">
            <float name="alpha" value="0.2"/>
            <rgb name="diffuse_reflectance" value="0.3, 0.5, 0.7"/>
        </bsdf>
    </shape>
</scene>
