<scene version="3.0.0">
  <default name="spp" value="16"/>
  <default name="res" value="32"/>
  <default name="bsdf" value="diffuse"/>
  <default name="a" value="45"/>
  <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
  <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/></film></sensor>
  <bsdf type="$bsdf" id="m"><rgb name="reflectance" value="\$0.5"/></bsdf>
  <shape type="sphere"><ref id="m"/><transform name="to_world"><rotate y="1" angle="$a"/></transform></shape>
</scene>
