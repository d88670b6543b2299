<scene version="3.0.0"><include filename="test_arealight_path.xml"/><include filename="fragments/single_sphere.xml"/><include filename="fragments/single_sphere.xml"/></scene>
