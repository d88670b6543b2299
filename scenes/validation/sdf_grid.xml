<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "sdf_grid": two `sdfgrid` shapes of the same signed-distance grid
  (assets/blob_sdf.vol: 24³ nodes, the union of a sphere and a rounded box), each
  in a `shapegroup` with a non-uniformly scaled `to_world` and placed by a rotating
  `instance`: one with the default `smooth` shading normals
  and a GGX `roughconductor` (which shows the shading normal), one with `analytic` normals
  and a diffuse BSDF, seen also in the conductor. Rectangle area light above, dim
  `constant` sky, diffuse floor. path, max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0, 1.6, 3.2" target="0, 0.45, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.08, 0.09, 0.12"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.7, 0.7, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="0.4, 2.4, 0.6"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="7, 6.5, 6"/>
        </emitter>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.45, 0.45, 0.4"/>
        </bsdf>
    </shape>

    <!-- rotations through instances, as Mitsuba asks (its tight voxel boxes assume a
         to_world without rotation); the grids' own to_world scale and translate -->
    <shape type="shapegroup" id="gold">
        <shape type="sdfgrid">
            <string name="filename" value="assets/blob_sdf.vol"/>
            <transform name="to_world">
                <translate value="-0.5, -0.5, -0.5"/>
                <scale value="1.1, 0.9, 1.2"/>
            </transform>
            <bsdf type="roughconductor">
                <string name="material" value="Au"/>
                <float name="alpha" value="0.15"/>
            </bsdf>
        </shape>
    </shape>
    <shape type="instance">
        <ref id="gold"/>
        <transform name="to_world">
            <rotate y="1" angle="35"/>
            <rotate x="1" angle="10"/>
            <translate value="-0.45, 0.42, 0"/>
        </transform>
    </shape>

    <shape type="shapegroup" id="blue">
        <shape type="sdfgrid">
            <string name="filename" value="assets/blob_sdf.vol"/>
            <string name="normals" value="analytic"/>
            <transform name="to_world">
                <translate value="-0.5, -0.5, -0.5"/>
                <scale value="0.8"/>
            </transform>
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.2, 0.5, 0.7"/>
            </bsdf>
        </shape>
    </shape>
    <shape type="instance">
        <ref id="blue"/>
        <transform name="to_world">
            <rotate z="1" angle="-25"/>
            <translate value="0.6, 0.38, 0.3"/>
        </transform>
    </shape>
</scene>
