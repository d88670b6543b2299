<?xml version="1.0" encoding="utf-8"?>
<!--
  Veach's multiple-importance-sampling test scene (E. Veach, "Robust Monte Carlo Methods
  for Light Transport Simulation", PhD thesis, Stanford 1997, fig. 9.2), rebuilt by hand.

  Four glossy plates of increasing roughness (GGX rough conductors, alpha 0.005, 0.02,
  0.05, 0.1, from the farthest plate to the nearest) reflect four spherical area lights
  of increasing radius (0.03, 0.1, 0.3, 0.9, left to right). The lights have EQUAL POWER:
  a sphere of radius r and radiance L emits Phi = L * 4 pi^2 r^2, so L = k / r^2 with
  k = 1 here (radiance 1111.1, 100, 11.111, 1.2346; Phi = 4 pi^2 = 39.48 each).

  What it shows: BSDF sampling is good where the lobe is narrow and the light large (top
  right), light sampling where the light is small and the lobe wide (bottom left); each
  is very noisy in the opposite corner. MIS (the `direct` integrator's default, power
  heuristic) is close to the better of the two everywhere.

  Geometry: camera at (0, 5, 14); the lights are a row at y = 4, z = -5. Each plate is a
  rectangle ([-1,1]^2 in z = 0, normal +z) scaled to 8 x 1, rotated about x so its normal
  is the half vector between the directions from its centre to the camera and to the
  centre of the light row, then moved to its centre (Mitsuba order: scale, rotate,
  translate). The angles are atan2(-n_y, n_z) of that half vector n.

  Render: montelux render scenes/veach-mis.xml (option spp 16, output veach.png)
          mitsuba scenes/veach-mis.xml -D spp=64
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <!-- direct illumination: one emitter sample and one BSDF sample, combined by MIS -->
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="1"/>
    </integrator>

    <!-- ==================== Sensor ==================== -->
    <sensor type="perspective">
        <string name="fov_axis" value="x"/>
        <float name="fov" value="44"/>
        <transform name="to_world">
            <lookat origin="0, 5, 14" target="0, 0.85, -1" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="160"/>
            <integer name="height" value="100"/>
            <rfilter type="box"/>
            <string name="pixel_format" value="rgb"/>
        </film>
    </sensor>

    <!-- ==================== Plates (glossy, increasing roughness) ==================== -->
    <!-- farthest plate: nearly a mirror -->
    <shape type="rectangle" id="plate1">
        <transform name="to_world">
            <scale value="4, 0.5, 1"/>
            <rotate x="1" angle="-67.29"/>
            <translate value="0, 0.5, -3"/>
        </transform>
        <bsdf type="roughconductor">
            <string name="material" value="Al"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.005"/>
        </bsdf>
    </shape>
    <shape type="rectangle" id="plate2">
        <transform name="to_world">
            <scale value="4, 0.5, 1"/>
            <rotate x="1" angle="-76.72"/>
            <translate value="0, 0, -1"/>
        </transform>
        <bsdf type="roughconductor">
            <string name="material" value="Al"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.02"/>
        </bsdf>
    </shape>
    <shape type="rectangle" id="plate3">
        <transform name="to_world">
            <scale value="4, 0.5, 1"/>
            <rotate x="1" angle="-83.03"/>
            <translate value="0, -0.5, 1"/>
        </transform>
        <bsdf type="roughconductor">
            <string name="material" value="Al"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.05"/>
        </bsdf>
    </shape>
    <!-- nearest plate: roughest -->
    <shape type="rectangle" id="plate4">
        <transform name="to_world">
            <scale value="4, 0.5, 1"/>
            <rotate x="1" angle="-88.30"/>
            <translate value="0, -1, 3"/>
        </transform>
        <bsdf type="roughconductor">
            <string name="material" value="Al"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.1"/>
        </bsdf>
    </shape>

    <!-- ==================== Lights (equal power: radiance = 1 / r^2) ==================== -->
    <shape type="sphere">
        <point name="center" x="-3.75" y="4" z="-5"/>
        <float name="radius" value="0.03"/>
        <emitter type="area">
            <rgb name="radiance" value="1111.1, 1111.1, 1111.1"/>
        </emitter>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1.25" y="4" z="-5"/>
        <float name="radius" value="0.1"/>
        <emitter type="area">
            <rgb name="radiance" value="100, 100, 100"/>
        </emitter>
    </shape>
    <shape type="sphere">
        <point name="center" x="1.25" y="4" z="-5"/>
        <float name="radius" value="0.3"/>
        <emitter type="area">
            <rgb name="radiance" value="11.111, 11.111, 11.111"/>
        </emitter>
    </shape>
    <shape type="sphere">
        <point name="center" x="3.75" y="4" z="-5"/>
        <float name="radius" value="0.9"/>
        <emitter type="area">
            <rgb name="radiance" value="1.2346, 1.2346, 1.2346"/>
        </emitter>
    </shape>

    <!-- ==================== Dark diffuse backdrop (back wall and floor) ==================== -->
    <bsdf type="diffuse" id="dark">
        <rgb name="reflectance" value="0.05, 0.05, 0.05"/>
    </bsdf>
    <shape type="rectangle" id="wall">
        <transform name="to_world">
            <scale value="20, 20, 1"/>
            <translate value="0, 0, -9"/>
        </transform>
        <ref id="dark"/>
    </shape>
    <shape type="rectangle" id="floor">
        <transform name="to_world">
            <scale value="20, 20, 1"/>
            <rotate x="1" angle="-90"/>
            <translate value="0, -2.5, 0"/>
        </transform>
        <ref id="dark"/>
    </shape>
</scene>
