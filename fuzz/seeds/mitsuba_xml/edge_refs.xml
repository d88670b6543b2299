<scene version="3.0.0">
  <bsdf type="twosided" id="a"><ref id="b"/></bsdf>
  <bsdf type="twosided" id="b"><ref id="a"/></bsdf>
  <alias id="a" as="c"/>
  <texture type="checkerboard" id="t"/>
  <shape type="shapegroup" id="g"><shape type="sphere"><ref id="c"/></shape></shape>
  <shape type="instance"><ref id="g"/></shape>
  <shape type="instance"><ref id="g"/><transform name="to_world"><matrix value="1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1"/><lookat origin="0,0,1" target="0,0,0" up="0,1,0"/></transform></shape>
  <emitter type="spot"><spectrum name="intensity" type="blackbody"><float name="temperature" value="6500"/></spectrum></emitter>
  <emitter type="constant"><spectrum name="radiance" type="regular"><float name="wavelength_min" value="400"/><float name="wavelength_max" value="700"/><string name="values" value="1,2,3"/></spectrum></emitter>
</scene>
