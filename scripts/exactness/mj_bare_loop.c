/* A bare MuJoCo 2.2 loop doing exactly what Gymnasium 1.4.0's MujocoEnv does for a v4 task, with no
 * harness code in between: load the MJCF file, mj_resetData, mj_forward (set_state at qpos0 with
 * zero velocity), then per action row: ctrl = action (parsed as float32, as Gymnasium casts it),
 * mj_step frame_skip times, mj_rnePostConstraint. Prints one JSON line per step with qpos and qvel
 * at full precision (%.17g round-trips a double), the format `mujoco-train replay` prints.
 *
 * Build:  gcc -O2 -o mj_bare_loop scripts/exactness/mj_bare_loop.c -lmujoco
 * Run on Debian's library:  ./mj_bare_loop ant.xml actions.csv 5 > debian.jsonl
 * Run on PyPI's library (same soname, libmujoco.so.2.2.2 in the wheel's mujoco/ folder):
 *   LD_LIBRARY_PATH=$VENV/lib/python3.10/site-packages/mujoco ./mj_bare_loop ant.xml actions.csv 5
 * scripts/exactness/ant-first-difference runs all of this and compares. */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void print_state(int step, const mjModel* m, const mjData* d) {
  printf("{\"step\":%d,\"qpos\":[", step);
  for (int i = 0; i < m->nq; i++) printf("%s%.17g", i ? "," : "", d->qpos[i]);
  printf("],\"qvel\":[");
  for (int i = 0; i < m->nv; i++) printf("%s%.17g", i ? "," : "", d->qvel[i]);
  printf("]}\n");
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s MODEL.xml ACTIONS.csv FRAME_SKIP\n", argv[0]);
    return 2;
  }
  char err[1000] = "";
  mjModel* m = mj_loadXML(argv[1], NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "cannot load %s: %s\n", argv[1], err);
    return 1;
  }
  FILE* f = fopen(argv[2], "r");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", argv[2]);
    return 1;
  }
  int frame_skip = atoi(argv[3]);
  fprintf(stderr, "mj_version %d (library at run time)\n", mj_version());
  mjData* d = mj_makeData(m);
  mj_resetData(m, d);
  mj_forward(m, d);
  print_state(0, m, d);
  char line[1 << 16];
  int step = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '\n' || line[0] == '#') continue;
    char* p = line;
    for (int i = 0; i < m->nu; i++) {
      char* end;
      d->ctrl[i] = (double)strtof(p, &end);
      if (end == p) {
        fprintf(stderr, "%s: row %d has fewer than %d numbers\n", argv[2], step + 1, m->nu);
        return 1;
      }
      p = end + (*end == ',');
    }
    for (int k = 0; k < frame_skip; k++) mj_step(m, d);
    mj_rnePostConstraint(m, d);
    print_state(++step, m, d);
  }
  fclose(f);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
