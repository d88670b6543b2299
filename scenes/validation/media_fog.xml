<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_fog": a camera inside fog. A `homogeneous` medium with grey float
  sigma_t and float albedo and the `isotropic` phase function, declared at the top level
  (id "fog") and referenced three ways: by the sensor (`<ref id="fog"/>`: the camera starts
  inside it), as the interior of a `null`-BSDF cube bounding it (`<ref name="interior"/>`),
  and as the exterior of a `null` sphere around the `point` light, so the light sits in a
  clear bubble inside the fog (a point light inside a scattering medium has an infinite
  variance from scattering events close to it; the bubble keeps them ≥ 0.35 away). A
  `constant` environment outside the cube is seen and lights the scene through the fog.
  Diffuse floor, diffuse and rough plastic spheres. volpath, max_depth 6.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpath">
        <integer name="max_depth" value="6"/>
    </integrator>

    <medium type="homogeneous" id="fog">
        <float name="sigma_t" value="0.2"/>
        <float name="albedo" value="0.8"/>
        <phase type="isotropic"/>
    </medium>

    <sensor type="perspective">
        <float name="fov" value="55"/>
        <transform name="to_world">
            <lookat origin="0.2, 1.0, 2.6" target="0, 0.55, 0" up="0, 1, 0"/>
        </transform>
        <ref id="fog"/>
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
        <rgb name="radiance" value="0.12, 0.15, 0.2"/>
    </emitter>

    <!-- the fog's boundary: [-3, 3] x [-0.5, 3] x [-3, 3] -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="3, 1.75, 3"/>
            <translate value="0, 1.25, 0"/>
        </transform>
        <bsdf type="null"/>
        <ref name="interior" id="fog"/>
    </shape>

    <!-- the point light in a clear bubble (vacuum inside, fog outside) -->
    <emitter type="point">
        <point name="position" x="0.9" y="1.5" z="-0.3"/>
        <rgb name="intensity" value="5, 4.2, 3.2"/>
    </emitter>
    <shape type="sphere">
        <point name="center" x="0.9" y="1.5" z="-0.3"/>
        <float name="radius" value="0.35"/>
        <bsdf type="null"/>
        <ref name="exterior" id="fog"/>
    </shape>

    <!-- floor y = 0, inside the fog -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2.5, 2.5, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.55, 0.5"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="-0.6" y="0.45" z="-0.2"/>
        <float name="radius" value="0.45"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.25, 0.2"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.5" y="0.3" z="0.5"/>
        <float name="radius" value="0.3"/>
        <bsdf type="roughplastic">
            <rgb name="diffuse_reflectance" value="0.2, 0.4, 0.7"/>
            <float name="alpha" value="0.2"/>
        </bsdf>
    </shape>
</scene>
