<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_smoke": a `heterogeneous` medium whose sigma_t is a `gridvolume`
  (assets/smoke.vol: 24 × 32 × 20 voxels, 1 channel, a procedural smoke plume; trilinear,
  the default)
  placed by `to_world` (scaled, rotated 30° about y; the file's own bbox is ignored), with
  `scale` 12, float albedo 0.9 and an `hg` phase function with negative g = -0.3 (back
  scattering). The medium is the nested `<medium name="interior">` of a `null` cube with
  the same `to_world`. Lit from the side by a rectangle area light and from above by a
  dim `constant` sky; diffuse floor. volpath, max_depth -1 (Russian roulette only).
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpath">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 1.1, 3.0" target="0, 0.75, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.06, 0.07, 0.1"/>
    </emitter>
    <!-- area light at x = 2.2 facing -x -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.8, 0.8, 1"/>
            <rotate y="1" angle="-90"/>
            <translate value="2.2, 1.2, 0.6"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="6, 5, 4"/>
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

    <!-- the cube [-1, 1]³ and the grid's unit cube both onto the same rotated box -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.5"/>
            <scale value="1.4, 1.6, 1.4"/>
            <rotate y="1" angle="30"/>
            <translate value="0, 0.82, 0"/>
        </transform>
        <bsdf type="null"/>
        <medium type="heterogeneous" name="interior">
            <volume type="gridvolume" name="sigma_t">
                <string name="filename" value="assets/smoke.vol"/>
                <transform name="to_world">
                    <translate value="-0.5, -0.5, -0.5"/>
                    <scale value="1.4, 1.6, 1.4"/>
                    <rotate y="1" angle="30"/>
                    <translate value="0, 0.82, 0"/>
                </transform>
            </volume>
            <float name="scale" value="12"/>
            <float name="albedo" value="0.9"/>
            <phase type="hg">
                <float name="g" value="-0.3"/>
            </phase>
        </medium>
    </shape>
</scene>
