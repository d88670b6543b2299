<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "ellipsoids_pc": the nine ellipsoids of assets/ellipsoids.ply (a
  3D-Gaussian PLY: log-scales, unnormalised quaternions, opacities) twice:
  `ellipsoids` (analytic) with `extent` 1.6 under a `to_world` that rotates, scales
  uniformly and translates them, diffuse; and `ellipsoidsmesh` (the default ico-sphere
  shell) with `scale_factor` 1.2 and `extent_adaptive_clamping` (per-ellipsoid extents
  from the opacities, one ellipsoid dropped below the 0.01 cut), a GGX `roughplastic`.
  Overlapping ellipsoids test the back-face culling. Rectangle area light, dim `constant`
  sky, diffuse floor. path, max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="42"/>
        <transform name="to_world">
            <lookat origin="0, 2.2, 2.8" target="0, 0.2, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.1, 0.1, 0.12"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6, 0.6, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="-0.5, 2.3, 0.5"/>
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
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.45, 0.4"/>
        </bsdf>
    </shape>

    <shape type="ellipsoids">
        <string name="filename" value="assets/ellipsoids.ply"/>
        <float name="extent" value="1.6"/>
        <transform name="to_world">
            <rotate y="1" angle="20"/>
            <scale value="1.1"/>
            <translate value="-0.55, 0.35, -0.1"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.3, 0.2"/>
        </bsdf>
    </shape>

    <shape type="ellipsoidsmesh">
        <string name="filename" value="assets/ellipsoids.ply"/>
        <float name="scale_factor" value="1.2"/>
        <boolean name="extent_adaptive_clamping" value="true"/>
        <transform name="to_world">
            <translate value="0.6, 0.3, 0.2"/>
        </transform>
        <bsdf type="roughplastic">
            <rgb name="diffuse_reflectance" value="0.2, 0.4, 0.6"/>
            <float name="alpha" value="0.2"/>
        </bsdf>
    </shape>
</scene>
