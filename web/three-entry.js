// What xjoint's 3D player (python/xjoint/view3d.py) uses of three.js, bundled by esbuild into
// one classic script (`make vendor`) that defines the global XJOINT_THREE; only these names
// (and what they need) are kept, so the player stays small.
export {
  AmbientLight, ArrowHelper, AxesHelper, BufferGeometry, Color, CylinderGeometry, DirectionalLight, Float32BufferAttribute,
  GridHelper, Line, LineBasicMaterial, Matrix4, Mesh, MeshLambertMaterial, PerspectiveCamera, Quaternion, Scene,
  SphereGeometry, Vector3, WebGLRenderer,
} from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
