<scene version="3.0.0"><include filename="edge_include_cycle.xml"/><include filename="."/><include filename="/"/></scene>
