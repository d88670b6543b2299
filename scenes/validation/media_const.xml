<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_const": a `heterogeneous` medium whose sigma_t is a `constvolume`
  with an RGB value (chromatic: delta tracking against the grey majorant max(sigma_t),
  with null collisions in the other channels), float albedo 0.7 and no phase element
  (the default `isotropic`). Mitsuba's heterogeneous medium exists only inside its sigma_t
  volume's bounding box, which for a constvolume is its `to_world` image of the unit cube;
  here that box, [-0.55, 0.55] x [0, 1.1] x [-0.55, 0.55], contains the `null` sphere that
  bounds the medium (radius 0.5, `<ref name="interior"/>`), so the box clips nothing.
  A point light outside the medium and a `constant` sky; diffuse floor. volpath,
  max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpath">
        <integer name="max_depth" value="4"/>
    </integrator>

    <medium type="heterogeneous" id="haze">
        <volume type="constvolume" name="sigma_t">
            <rgb name="value" value="3.0, 1.5, 0.6"/>
            <transform name="to_world">
                <translate value="-0.5, -0.5, -0.5"/>
                <scale value="1.1"/>
                <translate value="0, 0.55, 0"/>
            </transform>
        </volume>
        <float name="albedo" value="0.7"/>
    </medium>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0.3, 1.2, 2.6" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="32"/>
            <integer name="height" value="32"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.12, 0.13, 0.15"/>
    </emitter>
    <emitter type="point">
        <point name="position" x="-1.2" y="2.2" z="1.0"/>
        <rgb name="intensity" value="8, 8, 8"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2.5, 2.5, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.55, 0.55"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="0" y="0.55" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="null"/>
        <ref name="interior" id="haze"/>
    </shape>
</scene>
