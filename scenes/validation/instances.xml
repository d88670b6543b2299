<?xml version="1.0" encoding="utf-8"?>
<!--
  Validation scene "instances": two-level instancing. One `shapegroup` holds a mesh (a
  `cube`, diffuse orange) and an analytic `sphere` (GGX `roughconductor`, Au) and a `disk`
  (`roughplastic`), each with its own BSDF, in the group's object space; three `instance`s
  place it with rotations and non-uniform scales (the sphere becomes an ellipsoid, the
  disk an ellipse), a fourth only translated. Diffuse floor outside the group; lit by a
  rectangle area light and a constant environment; path tracer, max_depth 4.
-->
<scene version="3.0.0">
    <default name="spp" value="64"/>

    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 3.2, 6" target="0, 0.5, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.25, 0.28, 0.33"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.2, 1.2, 1"/>
            <rotate x="1" angle="90"/>
            <translate value="-1.5, 4, 1.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
        <emitter type="area">
            <rgb name="radiance" value="5, 4.6, 4.2"/>
        </emitter>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="5, 5, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.5, 0.45"/>
        </bsdf>
    </shape>

    <shape type="shapegroup" id="thing">
        <shape type="cube">
            <transform name="to_world">
                <scale value="0.3"/>
                <translate value="-0.5, 0.3, 0"/>
            </transform>
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.8, 0.35, 0.1"/>
            </bsdf>
        </shape>
        <shape type="sphere">
            <point name="center" x="0.4" y="0.35" z="0"/>
            <float name="radius" value="0.35"/>
            <bsdf type="roughconductor">
                <string name="material" value="Au"/>
                <string name="distribution" value="ggx"/>
                <float name="alpha" value="0.15"/>
            </bsdf>
        </shape>
        <shape type="disk">
            <transform name="to_world">
                <scale value="0.3"/>
                <rotate y="1" angle="30"/>
                <translate value="0, 0.5, -0.6"/>
            </transform>
            <bsdf type="roughplastic">
                <rgb name="diffuse_reflectance" value="0.1, 0.5, 0.2"/>
            </bsdf>
        </shape>
    </shape>

    <shape type="instance">
        <ref id="thing"/>
        <transform name="to_world">
            <translate value="-1.6, 0, 0.6"/>
        </transform>
    </shape>
    <shape type="instance">
        <ref id="thing"/>
        <transform name="to_world">
            <scale value="1.4, 0.7, 1.2"/>
            <rotate y="1" angle="50"/>
            <translate value="1.4, 0, 0.5"/>
        </transform>
    </shape>
    <shape type="instance">
        <ref id="thing"/>
        <transform name="to_world">
            <scale value="0.8, 1.6, 0.9"/>
            <rotate y="1" angle="-35"/>
            <rotate x="1" angle="12"/>
            <translate value="0, 0.05, -1.2"/>
        </transform>
    </shape>
    <shape type="instance">
        <ref id="thing"/>
        <transform name="to_world">
            <scale value="0.6, 0.6, 1.5"/>
            <rotate z="1" angle="20"/>
            <translate value="0.1, 0.15, 1.5"/>
        </transform>
    </shape>
</scene>
