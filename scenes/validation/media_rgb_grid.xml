<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_rgb_grid": a `heterogeneous` medium with chromatic extinction from
  a 3-channel `gridvolume` (assets/smoke_rgb.vol, 16³ RGB, trilinear, `to_world` onto
  [-0.6, 0.6] x [0.02, 1.22] x [-0.6, 0.6]), `scale` 10, float albedo 0.9, and a
  `blendphase` whose weight is a `gridvolume` (assets/weight.vol, 16³, same to_world)
  between `hg` g = 0.75 (weight 0) and `hg` g = -0.4 (weight 1). The medium is the
  nested interior of a `null` cube on the same box. Lit by the `envmap` sky
  (assets/sky.exr), hidden from the camera (`hide_emitters`: the background is black);
  diffuse floor. volpathmis (spectral MIS), max_depth 6.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpathmis">
        <integer name="max_depth" value="6"/>
        <boolean name="hide_emitters" value="true"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="42"/>
        <transform name="to_world">
            <lookat origin="-0.6, 1.2, 3.0" target="0, 0.5, 0" up="0, 1, 0"/>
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
            <scale value="2, 2, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.3, 0.3, 0.3"/>
        </bsdf>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.6"/>
            <translate value="0, 0.62, 0"/>
        </transform>
        <bsdf type="null"/>
        <medium type="heterogeneous" name="interior">
            <volume type="gridvolume" name="sigma_t">
                <string name="filename" value="assets/smoke_rgb.vol"/>
                <transform name="to_world">
                    <scale value="1.2"/>
                    <translate value="-0.6, 0.02, -0.6"/>
                </transform>
            </volume>
            <float name="scale" value="10"/>
            <float name="albedo" value="0.9"/>
            <phase type="blendphase">
                <volume type="gridvolume" name="weight">
                    <string name="filename" value="assets/weight.vol"/>
                    <transform name="to_world">
                        <scale value="1.2"/>
                        <translate value="-0.6, 0.02, -0.6"/>
                    </transform>
                </volume>
                <phase type="hg">
                    <float name="g" value="0.75"/>
                </phase>
                <phase type="hg">
                    <float name="g" value="-0.4"/>
                </phase>
            </phase>
        </medium>
    </shape>
</scene>
