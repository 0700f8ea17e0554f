/*
 * A stand-in for libmesasr with the C signatures of libMesaSR.h, for the backend's tests.
 *
 * It renders a recorded-style SR4000 scene instead of talking to a camera: a table plane seen
 * from 1.2 m along the optical axis with the camera pitched 35 degrees down, a box face 0.85 m
 * ahead in the lower middle of the image, the rows beyond the table's far edge (1.6 m ahead)
 * as 0xFFFF no-return pixels, and a dark two-column stripe at the
 * left edge (amplitude 5) that an amplitude threshold turns into distance 0, as the real
 * library does. Distance, amplitude and confidence are u16 images, row-major, row 0 at the top;
 * SR_CoordTrfFlt computes x/y/z in metres from the distance image in the camera's OWN axes
 * (x left, y up, z forward), so the backend's axis conversion is exercised.
 *
 * The pinhole rays use the same field of view (43.6 x 34.6 deg) as the backend's intrinsics,
 * so a test can check every converted point against CameraIntrinsics::ray.
 *
 * Faults are chosen per camera by options after a '#' in the Ethernet address, so tests that
 * run in parallel in one process do not interfere:
 *   192.168.1.42                 the camera (any other address: no camera, SR_OpenETH -1)
 *   #acquire_fails               SR_Acquire returns -1
 *   #hang_ms=N                   SR_Acquire sleeps N ms first
 *   #rows=N / #cols=N            report another frame size
 *   #no_confidence               image 2 is NULL even with AM_CONF_MAP
 *   #setting_fails               SR_SetIntegrationTime returns -2
 *   #close_marker=PATH           SR_Close writes "closed same_thread=0|1" to PATH, where 1
 *                                means every call came from the thread that opened the camera
 * Options are separated by ','. USB: serial 0x4000002f (or 0, the first camera) answers.
 * Image 2 (confidence) exists only when the mode has AM_CONF_MAP, like the real library.
 *
 * Build with -DSTANDIN_WITHOUT_COORD_TRF to leave SR_CoordTrfFlt out (a library missing a
 * symbol).
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SR_API __attribute__((visibility("default")))

enum ModulationFrq {
  MF_40MHz = 0, MF_30MHz, MF_21MHz, MF_20MHz, MF_19MHz, MF_60MHz, MF_15MHz, MF_10MHz,
  MF_29MHz, MF_31MHz, MF_14_5MHz, MF_15_5MHz, MF_LAST
};

#define AM_CONF_MAP 0x0100
#define KNOWN_IP "192.168.1.42"
#define KNOWN_SERIAL 0x4000002fu
#define MAX_SIDE_STANDIN 4096u
#define PI 3.14159265358979323846
#define TABLE_DEPTH 1.6
#define BOX_FACE_Z 0.85

typedef struct _CMesaDevice {
  unsigned int rows, cols;
  int mode;
  double max_range;
  unsigned short amp_threshold;
  int timeout_ms;
  int acquired;
  int acquire_fails;
  long hang_ms;
  int no_confidence;
  int setting_fails;
  char close_marker[512];
  pthread_t owner;
  int same_thread;
  unsigned short *distance, *amplitude, *confidence;
  float *rx, *ry, *rz; /* unit rays, camera axes */
} CMesaDevice;
typedef CMesaDevice *SRCAM;

static void check_thread(SRCAM cam) {
  if (!pthread_equal(cam->owner, pthread_self())) cam->same_thread = 0;
}

static const char *option(const char *opts, const char *key) {
  size_t n = strlen(key);
  const char *p = opts;
  while (p && *p) {
    if (strncmp(p, key, n) == 0 && (p[n] == '\0' || p[n] == ',' || p[n] == '=')) return p + n;
    p = strchr(p, ',');
    if (p) p++;
  }
  return NULL;
}

static long option_long(const char *opts, const char *key, long fallback) {
  const char *v = option(opts, key);
  if (v && *v == '=') return strtol(v + 1, NULL, 10);
  return fallback;
}

static void rays(SRCAM cam) {
  double fx = cam->cols * 0.5 / tan(43.6 * PI / 360.0);
  double fy = cam->rows * 0.5 / tan(34.6 * PI / 360.0);
  for (unsigned int v = 0; v < cam->rows; v++) {
    for (unsigned int u = 0; u < cam->cols; u++) {
      size_t i = (size_t)v * cam->cols + u;
      /* optical (right, down) -> camera axes (left, up) */
      double x = -((u + 0.5) - cam->cols * 0.5) / fx;
      double y = -((v + 0.5) - cam->rows * 0.5) / fy;
      double n = sqrt(x * x + y * y + 1.0);
      cam->rx[i] = (float)(x / n);
      cam->ry[i] = (float)(y / n);
      cam->rz[i] = (float)(1.0 / n);
    }
  }
}

static SRCAM new_camera(const char *opts) {
  SRCAM cam = calloc(1, sizeof(CMesaDevice));
  if (!cam) return NULL;
  cam->rows = (unsigned int)option_long(opts, "rows", 144);
  cam->cols = (unsigned int)option_long(opts, "cols", 176);
  if (cam->rows > MAX_SIDE_STANDIN || cam->cols > MAX_SIDE_STANDIN) {
    free(cam);
    return NULL;
  }
  cam->max_range = 5.0;
  cam->timeout_ms = 3000;
  cam->acquire_fails = option(opts, "acquire_fails") != NULL;
  cam->hang_ms = option_long(opts, "hang_ms", 0);
  cam->no_confidence = option(opts, "no_confidence") != NULL;
  cam->setting_fails = option(opts, "setting_fails") != NULL;
  const char *marker = option(opts, "close_marker");
  if (marker && *marker == '=') {
    size_t len = strcspn(marker + 1, ",");
    if (len >= sizeof(cam->close_marker)) len = sizeof(cam->close_marker) - 1;
    memcpy(cam->close_marker, marker + 1, len);
    cam->close_marker[len] = '\0';
  }
  cam->owner = pthread_self();
  cam->same_thread = 1;
  size_t n = (size_t)cam->rows * cam->cols;
  if (n == 0) n = 1; /* a 0-sized camera still needs valid (unused) buffers */
  cam->distance = calloc(n, sizeof(unsigned short));
  cam->amplitude = calloc(n, sizeof(unsigned short));
  cam->confidence = calloc(n, sizeof(unsigned short));
  cam->rx = calloc(n, sizeof(float));
  cam->ry = calloc(n, sizeof(float));
  cam->rz = calloc(n, sizeof(float));
  rays(cam);
  return cam;
}

SR_API int SR_OpenETH(SRCAM *srCam, const char *addr) {
  size_t known = strlen(KNOWN_IP);
  if (!srCam || !addr || strncmp(addr, KNOWN_IP, known) != 0 ||
      (addr[known] != '\0' && addr[known] != '#'))
    return -1;
  *srCam = new_camera(addr[known] == '#' ? addr + known + 1 : "");
  return *srCam ? 1 : -1;
}

SR_API int SR_OpenUSB(SRCAM *srCam, unsigned int serialNumber) {
  if (!srCam || (serialNumber != 0 && serialNumber != KNOWN_SERIAL)) return -1;
  *srCam = new_camera("");
  return *srCam ? 1 : -1;
}

SR_API int SR_Close(SRCAM cam) {
  if (!cam) return -1;
  check_thread(cam);
  if (cam->close_marker[0]) {
    FILE *f = fopen(cam->close_marker, "w");
    if (f) {
      fprintf(f, "closed same_thread=%d\n", cam->same_thread);
      fclose(f);
    }
  }
  free(cam->distance);
  free(cam->amplitude);
  free(cam->confidence);
  free(cam->rx);
  free(cam->ry);
  free(cam->rz);
  free(cam);
  return 0;
}

SR_API int SR_SetMode(SRCAM cam, int mode) {
  check_thread(cam);
  cam->mode = mode;
  return 0;
}

SR_API unsigned int SR_GetRows(SRCAM cam) {
  check_thread(cam);
  return cam->rows;
}

SR_API unsigned int SR_GetCols(SRCAM cam) {
  check_thread(cam);
  return cam->cols;
}

SR_API void SR_SetTimeout(SRCAM cam, int ms) {
  check_thread(cam);
  cam->timeout_ms = ms;
}

SR_API int SR_SetIntegrationTime(SRCAM cam, unsigned char intTime) {
  check_thread(cam);
  (void)intTime;
  return cam->setting_fails ? -2 : 0;
}

SR_API int SR_SetModulationFrequency(SRCAM cam, enum ModulationFrq modFrq) {
  check_thread(cam);
  switch (modFrq) {
    case MF_29MHz: cam->max_range = 5.17; return 0;
    case MF_30MHz: cam->max_range = 5.0; return 0;
    case MF_31MHz: cam->max_range = 4.84; return 0;
    case MF_14_5MHz: cam->max_range = 10.34; return 0;
    case MF_15MHz: cam->max_range = 10.0; return 0;
    case MF_15_5MHz: cam->max_range = 9.68; return 0;
    default: return -1;
  }
}

SR_API int SR_SetAmplitudeThreshold(SRCAM cam, unsigned short val) {
  check_thread(cam);
  cam->amp_threshold = val;
  return 0;
}

SR_API int SR_SetAutoExposure(SRCAM cam, unsigned char minIntTime, unsigned char maxIntTime,
                              unsigned char percentOverPos, unsigned char desiredPos) {
  check_thread(cam);
  (void)maxIntTime;
  (void)desiredPos;
  if (minIntTime != 0xff && percentOverPos > 100) return -1;
  return 0;
}

SR_API int SR_GetDeviceString(SRCAM cam, char *buf, int buflen) {
  check_thread(cam);
  if (!buf || buflen <= 0) return -1;
  int n = snprintf(buf, (size_t)buflen,
                   "VendorID:0x%04x, ProductID:0x%04x, Manufacturer:'%s', Product:'%s'", 0x1ad2,
                   0x0074, "MESA Imaging", "SR4000 stand-in");
  return n < 0 ? -1 : n;
}

/* Renders the scene into the three images. */
static void render(SRCAM cam) {
  /* Camera pitched down by 35 deg, table 1.2 m along the optical axis: world "up" in camera
   * axes is (0, cos a, -sin a) and the table is the plane up . p = -h, h = 1.2 sin a. */
  const double a = 35.0 * PI / 180.0;
  const double up_y = cos(a), up_z = -sin(a), h = 1.2 * sin(a);
  for (unsigned int v = 0; v < cam->rows; v++) {
    for (unsigned int u = 0; u < cam->cols; u++) {
      size_t i = (size_t)v * cam->cols + u;
      double ry = cam->ry[i], rz = cam->rz[i];
      double along_up = up_y * ry + up_z * rz;
      double t = along_up < -1e-6 ? -h / along_up : INFINITY;
      /* The table ends 1.6 m ahead (horizontally); beyond it nothing is within range. */
      if (t * (sin(a) * ry + cos(a) * rz) > TABLE_DEPTH) t = INFINITY;
      double cos_incidence = -along_up;
      int in_box = u >= cam->cols * 2 / 5 && u < cam->cols * 3 / 5 && v >= cam->rows * 11 / 20 &&
                   v < cam->rows * 4 / 5;
      if (in_box) {
        double t_box = BOX_FACE_Z / rz;
        if (t_box < t) {
          t = t_box;
          cos_incidence = rz;
        }
      }
      unsigned short d, amp, conf;
      if (!(t < cam->max_range)) {
        d = 0xFFFF; /* no return within the unambiguous range */
        amp = 12;
        conf = 0;
      } else {
        double scaled = t / cam->max_range * 65535.0;
        d = (unsigned short)(scaled < 1.0 ? 1.0 : (scaled > 65534.0 ? 65534.0 : scaled + 0.5));
        double amp_f = 4000.0 * cos_incidence / (t * t);
        amp = (unsigned short)(amp_f > 65535.0 ? 65535.0 : amp_f);
        double conf_f = amp_f * 16.0;
        conf = (unsigned short)(conf_f > 65535.0 ? 65535.0 : conf_f);
      }
      if (u < 2) {
        amp = 5; /* dark stripe: valid range, very little light */
        conf = 80;
      }
      if (amp < cam->amp_threshold) d = 0;
      cam->distance[i] = d;
      cam->amplitude[i] = amp;
      cam->confidence[i] = conf;
    }
  }
}

SR_API int SR_Acquire(SRCAM cam) {
  check_thread(cam);
  if (cam->hang_ms > 0) {
    struct timespec ts = {cam->hang_ms / 1000, (cam->hang_ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
  }
  if (cam->acquire_fails) return -1;
  render(cam);
  cam->acquired = 1;
  return (int)((size_t)cam->rows * cam->cols * 3 * sizeof(unsigned short));
}

SR_API void *SR_GetImage(SRCAM cam, unsigned char idx) {
  check_thread(cam);
  if (!cam->acquired) return NULL;
  switch (idx) {
    case 0: return cam->distance;
    case 1: return cam->amplitude;
    case 2: return (cam->mode & AM_CONF_MAP) && !cam->no_confidence ? cam->confidence : NULL;
    default: return NULL;
  }
}

#ifndef STANDIN_WITHOUT_COORD_TRF
SR_API int SR_CoordTrfFlt(SRCAM cam, float *x, float *y, float *z, int pitchX, int pitchY,
                          int pitchZ) {
  check_thread(cam);
  if (!cam->acquired || !x || !y || !z) return -1;
  size_t n = (size_t)cam->rows * cam->cols;
  for (size_t i = 0; i < n; i++) {
    /* From the (quantised) distance image, like the real library. */
    float r = (float)(cam->distance[i] / 65535.0 * cam->max_range);
    *(float *)((char *)x + i * (size_t)pitchX) = r * cam->rx[i];
    *(float *)((char *)y + i * (size_t)pitchY) = r * cam->ry[i];
    *(float *)((char *)z + i * (size_t)pitchZ) = r * cam->rz[i];
  }
  return 0;
}
#endif
