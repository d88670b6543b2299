<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "bspline_curves": cubic B-spline curves (`bsplinecurve`) against Mitsuba 3's
  Embree round B-spline curves. assets/bspline_strands.txt (made by scripts/make_references.py):
  a thick arch whose radius swells from 0.03 to 0.09, a wave of constant radius lying on the
  floor, a short tube pointing at the camera (its open mouth in view: the tubes have no end
  caps and their back faces are culled, so one sees through it), and a coil tapering to a
  closed tip. The file is read twice: once as is (diffuse), once rotated and moved (radii
  unchanged by to_world) under the `hair` BSDF (whose shading frame comes from the curve's
  dp/du: the fibre tangent is its y axis). Rectangle area light and a dim constant sky;
  diffuse floor. Path tracer, max_depth 8.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="8"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="38"/>
        <transform name="to_world">
            <lookat origin="0.1, 0.9, 2.6" target="0, 0.25, 0" up="0, 1, 0"/>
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

    <emitter type="constant">
        <rgb name="radiance" value="0.15, 0.17, 0.2"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5, 0.5, 1"/>
            <lookat origin="0.6, 1.8, 1.0" target="0, 0.2, 0" up="0, 1, 0"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="7, 6.5, 6"/>
        </emitter>
    </shape>

    <!-- floor: y = 0 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.5, 0.45"/>
        </bsdf>
    </shape>

    <shape type="bsplinecurve">
        <string name="filename" value="assets/bspline_strands.txt"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.35, 0.2"/>
        </bsdf>
    </shape>

    <!-- the same curves rotated and moved back, under the hair BSDF -->
    <shape type="bsplinecurve">
        <string name="filename" value="assets/bspline_strands.txt"/>
        <transform name="to_world">
            <rotate y="1" angle="150"/>
            <translate value="-0.1, 0.0, -0.75"/>
        </transform>
        <bsdf type="hair">
            <float name="eumelanin" value="0.3"/>
            <float name="pheomelanin" value="0.4"/>
        </bsdf>
    </shape>
</scene>
