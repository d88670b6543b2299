<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_rough": a `roughdielectric` sphere (GGX, alpha 0.25, ior 1.33)
  filled with a `homogeneous` medium whose grey float sigma_t 1.0 is multiplied by `scale`
  2.5 and whose albedo is a `gridvolume` (assets/albedo.vol, 8³ RGB, trilinear, `to_world`
  onto the sphere's bounding box: a spatially varying albedo), with the `rayleigh` phase
  function. Lit by a large rectangle area light and a `constant` sky, both reached from
  inside only through the rough boundary (shadow rays cannot cross it). Diffuse floor.
  volpath, max_depth 6.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpath">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0.4, 1.4, 2.9" target="0, 0.55, 0" up="0, 1, 0"/>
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

    <emitter type="constant">
        <rgb name="radiance" value="0.35, 0.4, 0.5"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.2, 1.2, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="-0.6, 2.5, 0.4"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="2.2, 2.0, 1.8"/>
        </emitter>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.5, 0.5"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="0" y="0.6" z="0"/>
        <float name="radius" value="0.6"/>
        <bsdf type="roughdielectric">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.25"/>
            <float name="int_ior" value="1.33"/>
        </bsdf>
        <medium type="homogeneous" name="interior">
            <float name="sigma_t" value="1.0"/>
            <float name="scale" value="2.5"/>
            <volume type="gridvolume" name="albedo">
                <string name="filename" value="assets/albedo.vol"/>
                <!-- the unit cube onto [-0.6, 0.6] x [0, 1.2] x [-0.6, 0.6] -->
                <transform name="to_world">
                    <translate value="-0.5, 0, -0.5"/>
                    <scale value="1.2"/>
                </transform>
            </volume>
            <phase type="rayleigh"/>
        </medium>
    </shape>
</scene>
