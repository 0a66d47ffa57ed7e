// th_gltf_pose GLB FACE_MESH.obj OUT.obj [NAME=WEIGHT…] [--time T]: poses an exported GLB with the
// test evaluator (tests/support/gltf_eval.h: base + Σ w·target, skinning, node transforms) at
// the given morph weights (rest pose) or at animation time T, and writes the result as an OBJ in
// the face's vertex order with the face mesh's triangles and UVs, so it can be rendered as a face
// (scripts/render-gltf-preview.sh).
#include <iostream>
#include <map>
#include <string>

#include "common/error.h"
#include "common/obj_io.h"
#include "gltf_eval.h"

int main(int argc, char** argv) {
  try {
    if (argc < 4) {
      std::cerr << "usage: th_gltf_pose GLB FACE_MESH.obj OUT.obj [NAME=WEIGHT…] [--time T]\n";
      return 2;
    }
    const th::test::GltfEval eval(argv[1]);
    th::Mesh mesh = th::readObj(argv[2]);
    std::map<std::string, double> weights;
    double time = -1;
    for (int i = 4; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--time" && i + 1 < argc) {
        time = std::stod(argv[++i]);
        continue;
      }
      const size_t eq = a.find('=');
      if (eq == std::string::npos) throw std::runtime_error("expected NAME=WEIGHT, got " + a);
      weights[a.substr(0, eq)] = std::stod(a.substr(eq + 1));
    }
    const auto names =
        eval.json()["meshes"][0]["extras"]["targetNames"].get<std::vector<std::string>>();
    for (const auto& [name, w] : weights)
      if (std::find(names.begin(), names.end(), name) == names.end())
        throw std::runtime_error("the GLB has no morph target " + name);
    const auto posed = eval.evaluate(time, weights);
    for (const auto& [v, p] : posed) {
      if (v < 0 || v >= mesh.vertexCount()) throw std::runtime_error("_TH_VERTEX out of range");
      mesh.V.row(v) = p.transpose();
    }
    th::writeObj(argv[3], mesh, nullptr, std::string("th_gltf_pose ") + argv[1]);
    std::cout << "posed " << posed.size() << " vertices -> " << argv[3] << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "th_gltf_pose: " << e.what() << "\n";
    return 2;
  }
}
