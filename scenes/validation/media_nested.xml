<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_nested": two media, one inside the other, no environment. A
  thin chromatic fog (`homogeneous`, RGB sigma_t, float albedo 0.9, `hg` g = 0.4, id
  "fog") fills a `null` box that the camera, in vacuum, looks into; inside the box a
  `null` sphere whose interior is a dense grey medium (`homogeneous`, sigma_t 4, RGB
  albedo, isotropic; a nested `<medium name="interior">`) and whose exterior is the fog
  (`<ref name="exterior"/>`), so rays cross fog → dense → fog. The only light is an area
  emitter inside the fog: a one-sided rectangle facing down under the box's top. Diffuse
  floor inside the box. volpath, max_depth 6.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpath">
        <integer name="max_depth" value="6"/>
    </integrator>

    <medium type="homogeneous" id="fog">
        <rgb name="sigma_t" value="0.25, 0.35, 0.5"/>
        <float name="albedo" value="0.9"/>
        <phase type="hg">
            <float name="g" value="0.4"/>
        </phase>
    </medium>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 1.3, 3.6" target="0, 0.8, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="40"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <!-- the fog box [-1.5, 1.5] x [-0.2, 2.2] x [-1.5, 1.5] -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="1.5, 1.2, 1.5"/>
            <translate value="0, 1.0, 0"/>
        </transform>
        <bsdf type="null"/>
        <ref name="interior" id="fog"/>
    </shape>

    <!-- the area light inside the fog, at y = 2, facing down -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5, 0.5, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="0.3, 2.0, -0.2"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="8, 7.5, 7"/>
        </emitter>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.4, 1.4, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.6, 0.6"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.2" y="0.6" z="0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="null"/>
        <ref name="exterior" id="fog"/>
        <medium type="homogeneous" name="interior">
            <float name="sigma_t" value="4"/>
            <rgb name="albedo" value="0.95, 0.7, 0.35"/>
        </medium>
    </shape>
</scene>
