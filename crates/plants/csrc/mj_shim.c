/* polebench's accessor shim over MuJoCo's C API. Rust never sees mjModel/mjData layouts: every
 * field it needs is read through a function here, so the Rust side is independent of how a given
 * MuJoCo release lays out its structs. Only what polebench uses is exposed. */
#include <mujoco/mujoco.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT in the working directory.
 * We capture the text instead so the Rust side can put it in the error it returns. */
static _Thread_local char pb_last_warning[1024];

static void pb_warning_handler(const char* msg) {
  snprintf(pb_last_warning, sizeof pb_last_warning, "%s", msg);
}

void pb_install_handlers(void) { mju_user_warning = pb_warning_handler; }

const char* pb_last_warning_text(void) { return pb_last_warning; }

int pb_version(void) { return mj_version(); }
const char* pb_version_string(void) { return mj_versionString(); }

/* Names of the warning counters, by MuJoCo's own enum so a reordering cannot mislabel them. */
const char* pb_warning_name(int i) {
  switch (i) {
    case mjWARN_INERTIA: return "inertia";
    case mjWARN_CONTACTFULL: return "contact list full";
    case mjWARN_CNSTRFULL: return "constraints full";
    case mjWARN_VGEOMFULL: return "visual geoms full";
    case mjWARN_BADQPOS: return "bad qpos";
    case mjWARN_BADQVEL: return "bad qvel";
    case mjWARN_BADQACC: return "bad qacc";
    case mjWARN_BADCTRL: return "bad ctrl";
    default: return "other";
  }
}

mjModel* pb_load_xml_file(const char* path, char* err, int err_len) {
  return mj_loadXML(path, NULL, err, err_len);
}

/* Load from an in-memory XML string through MuJoCo's virtual file system. The VFS API changed in
 * MuJoCo 3 (mj_addBufferVFS, opaque mjVFS); build.rs defines PB_HAVE_ADD_BUFFER_VFS when the
 * header declares it, so both APIs are handled without guessing from version numbers. */
mjModel* pb_load_xml_string(const char* xml, char* err, int err_len) {
  const char* name = "polebench_model.xml";
  size_t len = strlen(xml);
  mjVFS* vfs = (mjVFS*)malloc(sizeof(mjVFS));
  if (!vfs) {
    snprintf(err, err_len, "out of memory allocating the MuJoCo VFS");
    return NULL;
  }
  mj_defaultVFS(vfs);
#ifdef PB_HAVE_ADD_BUFFER_VFS
  if (mj_addBufferVFS(vfs, name, xml, (int)len) != 0) {
    snprintf(err, err_len, "could not add the model to MuJoCo's VFS");
    mj_deleteVFS(vfs);
    free(vfs);
    return NULL;
  }
#else
  if (mj_makeEmptyFileVFS(vfs, name, (int)len) != 0) {
    snprintf(err, err_len, "could not add the model to MuJoCo's VFS");
    mj_deleteVFS(vfs);
    free(vfs);
    return NULL;
  }
  int i = mj_findFileVFS(vfs, name);
  memcpy(vfs->filedata[i], xml, len);
#endif
  mjModel* m = mj_loadXML(name, vfs, err, err_len);
  mj_deleteVFS(vfs);
  free(vfs);
  return m;
}

void pb_delete_model(mjModel* m) { mj_deleteModel(m); }
mjData* pb_make_data(const mjModel* m) { return mj_makeData(m); }
void pb_delete_data(mjData* d) { mj_deleteData(d); }

int pb_nq(const mjModel* m) { return m->nq; }
int pb_nv(const mjModel* m) { return m->nv; }
int pb_nu(const mjModel* m) { return m->nu; }
double pb_timestep(const mjModel* m) { return m->opt.timestep; }

double* pb_qpos(mjData* d) { return d->qpos; }
double* pb_qvel(mjData* d) { return d->qvel; }
double* pb_qacc(mjData* d) { return d->qacc; }
double* pb_ctrl(mjData* d) { return d->ctrl; }
double pb_time(const mjData* d) { return d->time; }
/* Potential and kinetic energy, filled by mj_forward when the model enables the energy flag. */
double pb_energy(const mjData* d, int i) { return d->energy[i]; }

int pb_nwarning(void) { return mjNWARNING; }
int pb_warning_number(const mjData* d, int i) { return d->warning[i].number; }
int pb_warning_lastinfo(const mjData* d, int i) { return d->warning[i].lastinfo; }

/* The capture buffer is cleared first, so any text read after a call belongs to that call. */
void pb_forward(const mjModel* m, mjData* d) {
  pb_last_warning[0] = 0;
  mj_forward(m, d);
}
void pb_step(const mjModel* m, mjData* d) {
  pb_last_warning[0] = 0;
  mj_step(m, d);
}
