// caoa.sim: the simulated world (`caoa simulate`) and the demo's room (`caoa demo`'s world), with
// the options of the commands.
#include "caoa/pybind/common.h"
#include "caoa/sim/demo_world.h"
#include "caoa/sim/simulate_job.h"
#include "caoa/util/shard.h"

namespace caoa {
namespace python {

void BindSim(py::module_& m) {
  m.def(
      "simulate_world",
      [](const Path& out, py::kwargs kwargs) {
        WorldChoice choice;
        choice.out_dir = out;
        SimulateJobOptions options;
        std::string shard = "0/1";
        Kwargs r("simulate_world", kwargs);
        r.Read("world", &choice.world);
        r.Read("scenes", &choice.scenes);
        r.Read("seed", &choice.seed);
        r.Read("first_index", &choice.first_index);
        r.Read("cad_split", &choice.cad_split);
        r.Read("objects", &choice.objects);
        r.Read("frames", &choice.frames);
        r.Read("shard", &shard);
        r.Read("resume", &choice.resume);
        r.Read("compare_real", &options.compare_real);
        r.Read("pictures", &options.pictures);
        r.Done();
        choice.shard = ParseShard(shard);
        SimulateJobReport report;
        {
          py::gil_scoped_release release;
          options.world = WorldOptionsOf(choice);
          report = RunSimulateJob(options);  // Checks the options as `caoa simulate` does.
        }
        py::list scenes;
        for (const SceneSummary& s : report.scenes) {
          py::dict d;
          d["scene_id"] = s.scene_id;
          d["room_type"] = s.room_type;
          d["annotated_objects"] = s.annotated_objects;
          d["placed_objects"] = s.placed_objects;
          d["vertices"] = s.vertices;
          d["faces"] = s.faces;
          d["seconds"] = s.seconds;
          scenes.append(d);
        }
        py::dict result;
        result["scenes"] = scenes;
        result["pictures"] = report.pictures;
        result["finalized"] = report.finalized;
        result["scans"] = report.scans;
        result["statistics"] = report.statistics;
        result["dir"] = out.value;
        return result;
      },
      py::arg("out"),
      "Generates a simulated world under `out` (ScanNet scans, Scan2CAD annotations, a ShapeNet "
      "layout CAD library), as `caoa simulate --out OUT`, with its options: world='train'|'val'|"
      "'tiny' (the named world's defaults), scenes, seed, first_index, cad_split, objects, "
      "frames, shard='i/N', resume, compare_real, pictures=2. Returns a dict: scenes (per-scene "
      "summaries), pictures, finalized, scans, statistics, dir. The GIL is released.");
  m.def(
      "simulate_demo_world",
      [](py::kwargs kwargs) {
        DemoWorldOptions options;
        Kwargs r("simulate_demo_world", kwargs);
        r.Read("work", &options.work_dir);
        r.Read("objects", &options.num_objects);
        r.Read("seed", &options.seed);
        r.Done();
        DemoWorld world;
        {
          py::gil_scoped_release release;
          world = SimulateDemoWorld(options);
        }
        py::dict result;
        result["dir"] = world.dir;
        result["cached"] = world.cached;
        result["seconds"] = world.seconds;
        return result;
      },
      "The room of `caoa demo` (work='out/demo', objects=10, seed=7), generated once into "
      "<work>/world_seed<seed>_<objects> and reused: a dict of dir, cached, seconds.");
}

}  // namespace python
}  // namespace caoa
