<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "media_smoke_nearest": single scattering (volpath, max_depth 2) in a
  `heterogeneous` medium whose sigma_t is the `gridvolume` assets/blocks.vol (a coarse
  10 × 14 × 8 smoke plume) placed by the bounding box stored in the file (`use_grid_bbox`:
  [-0.7, 0.05, -0.7] – [0.7, 1.45, 0.7]) and looked up with `filter_type` nearest (voxels
  0.14 × 0.1 × 0.175 wide: visible blocks), `scale` 30, float albedo 0.8,
  and a `blendphase` of `isotropic` and `hg` (g = 0.7) with the constant weight 0.3. The
  medium (id "smoke") is the interior of a `null` cube on the grid's bbox, by
  `<ref name="interior"/>`. An area emitter inside the medium: a small emitting sphere
  (black diffuse) in the plume, seen through the smoke and lighting it and the floor.
  Dim `constant` sky.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="volpath">
        <integer name="max_depth" value="2"/>
    </integrator>

    <medium type="heterogeneous" id="smoke">
        <volume type="gridvolume" name="sigma_t">
            <string name="filename" value="assets/blocks.vol"/>
            <boolean name="use_grid_bbox" value="true"/>
            <string name="filter_type" value="nearest"/>
        </volume>
        <float name="scale" value="30"/>
        <float name="albedo" value="0.8"/>
        <phase type="blendphase">
            <float name="weight" value="0.3"/>
            <phase type="isotropic"/>
            <phase type="hg">
                <float name="g" value="0.7"/>
            </phase>
        </phase>
    </medium>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0.8, 1.3, 2.8" target="0, 0.7, 0" up="0, 1, 0"/>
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
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.5, 0.5"/>
        </bsdf>
    </shape>

    <!-- the grid's bbox -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.7"/>
            <translate value="0, 0.75, 0"/>
        </transform>
        <bsdf type="null"/>
        <ref name="interior" id="smoke"/>
    </shape>

    <!-- the emitter inside the smoke -->
    <shape type="sphere">
        <point name="center" x="0.05" y="0.6" z="0.05"/>
        <float name="radius" value="0.12"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="7, 5.5, 3.5"/>
        </emitter>
    </shape>
</scene>
