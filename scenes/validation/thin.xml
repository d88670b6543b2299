<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "thin": image-based and textured materials. An EXR sky (envmap,
  importance-sampled) and a directional sun light a floor with an sRGB PNG tile texture
  (bitmap, bilinear, repeated); a window pane of thindielectric; a panel cut out by a
  mask whose opacity is a greyscale PNG, over a twosided BSDF with different front and
  back colours; a diffuse sphere behind the pane. Path tracer, max_depth 6. The textures
  are made by scripts/make_references.py (assets/).
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="48"/>
        <transform name="to_world">
            <lookat origin="0.2, 1.1, 3.0" target="0, 0.4, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="64"/>
            <rfilter type="gaussian"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/sky.exr"/>
        <float name="scale" value="1.0"/>
    </emitter>
    <emitter type="directional">
        <vector name="direction" x="-0.45" y="-1" z="-0.6"/>
        <rgb name="irradiance" value="1.6, 1.5, 1.3"/>
    </emitter>

    <!-- floor: y = 0, 6 x 6, tiles repeated 3 x 3 -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3, 3, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/tiles.png"/>
                <transform name="to_uv">
                    <scale x="3" y="3"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- window pane: 0.6 x 0.8, standing on the floor, turned 25 degrees -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.3, 0.4, 1"/>
            <rotate y="1" angle="25"/>
            <translate value="0.45, 0.4, 0.45"/>
        </transform>
        <bsdf type="thindielectric">
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.7" y="0.3" z="-0.35"/>
        <float name="radius" value="0.3"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.75, 0.75, 0.75"/>
        </bsdf>
    </shape>

    <!-- cut-out panel: 0.9 x 0.9, front (+z) orange, back blue -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.45, 0.45, 1"/>
            <rotate y="1" angle="-30"/>
            <translate value="-0.55, 0.46, -0.25"/>
        </transform>
        <bsdf type="mask">
            <texture type="bitmap" name="opacity">
                <string name="filename" value="assets/holes.png"/>
            </texture>
            <bsdf type="twosided">
                <bsdf type="diffuse">
                    <rgb name="reflectance" value="0.8, 0.45, 0.1"/>
                </bsdf>
                <bsdf type="diffuse">
                    <rgb name="reflectance" value="0.1, 0.3, 0.8"/>
                </bsdf>
            </bsdf>
        </bsdf>
    </shape>
</scene>
