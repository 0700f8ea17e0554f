//! The vendor library, `libmesasr`, loaded at run time and every function resolved at once.
//!
//! Loading at run time (not linking) lets the project build and test on machines without the
//! MESA driver; resolving the whole symbol table when the library is opened turns "this is not
//! the library we expect" into one clear error at start-up rather than a failure in the middle
//! of a mission.
//!
//! The signatures follow `libMesaSR.h` / `definesSR.h` (© 2008 MESA Imaging SA, the revision
//! with the `SR_API(RETURN)` export macro, `SR_GetDeviceString` and "The result values are in
//! m" on `SR_CoordTrfFlt`), as quoted in public projects such as TRACLabs' ROS
//! `swissranger_camera` driver and MITK's ToF module:
//!
//! ```c
//! typedef struct _CMesaDevice *SRCAM;                       // opaque handle
//! int  SR_OpenETH(SRCAM* srCam, const char* addr);          // <= 0: failed (cameras opened)
//! int  SR_OpenUSB(SRCAM* srCam, unsigned int serialNumber); // <= 0: failed
//! int  SR_Close(SRCAM srCam);                               // < 0: error
//! int  SR_SetMode(SRCAM srCam, int mode);
//! int  SR_Acquire(SRCAM srCam);                             // bytes transferred, < 0 failed
//! unsigned int SR_GetRows(SRCAM srCam);
//! unsigned int SR_GetCols(SRCAM srCam);
//! void* SR_GetImage(SRCAM srCam, unsigned char idx);        // 0 distance, 1 amplitude, 2 conf.
//! int  SR_CoordTrfFlt(SRCAM srCam, float *x, float *y, float *z,
//!                     int pitchX, int pitchY, int pitchZ);  // pitches in bytes
//! int  SR_SetIntegrationTime(SRCAM srCam, unsigned char intTime);
//! int  SR_SetModulationFrequency(SRCAM srCam, enum ModulationFrq modFrq);
//! int  SR_SetAmplitudeThreshold(SRCAM srCam, unsigned short val);
//! int  SR_SetAutoExposure(SRCAM srCam, unsigned char minIntTime, unsigned char maxIntTime,
//!                         unsigned char percentOverPos, unsigned char desiredPos);
//! int  SR_GetDeviceString(SRCAM srCam, char* buf, int buflen);
//! void SR_SetTimeout(SRCAM srCam, int ms);                  // USB/Ethernet I/O timeout
//! ```
//!
//! `enum ModulationFrq` is passed as a C `int` (its values are small and non-negative, so every
//! C ABI this library was built for passes it like an `int`).

use std::ffi::{c_char, c_int, c_uchar, c_uint, c_ushort, c_void};
use std::path::{Path, PathBuf};

use libloading::Library;

use crate::error::Sr4000Error;

/// The opaque camera handle, `SRCAM`.
pub(crate) type SrCam = *mut c_void;

type OpenEth = unsafe extern "C" fn(*mut SrCam, *const c_char) -> c_int;
type OpenUsb = unsafe extern "C" fn(*mut SrCam, c_uint) -> c_int;
type Close = unsafe extern "C" fn(SrCam) -> c_int;
type SetMode = unsafe extern "C" fn(SrCam, c_int) -> c_int;
type Acquire = unsafe extern "C" fn(SrCam) -> c_int;
type GetSize = unsafe extern "C" fn(SrCam) -> c_uint;
type GetImage = unsafe extern "C" fn(SrCam, c_uchar) -> *mut c_void;
type CoordTrfFlt =
    unsafe extern "C" fn(SrCam, *mut f32, *mut f32, *mut f32, c_int, c_int, c_int) -> c_int;
type SetIntegrationTime = unsafe extern "C" fn(SrCam, c_uchar) -> c_int;
type SetModulationFrequency = unsafe extern "C" fn(SrCam, c_int) -> c_int;
type SetAmplitudeThreshold = unsafe extern "C" fn(SrCam, c_ushort) -> c_int;
type SetAutoExposure = unsafe extern "C" fn(SrCam, c_uchar, c_uchar, c_uchar, c_uchar) -> c_int;
type GetDeviceString = unsafe extern "C" fn(SrCam, *mut c_char, c_int) -> c_int;
type SetTimeout = unsafe extern "C" fn(SrCam, c_int);

/// The loaded library and every function this backend calls.
///
/// The function pointers stay valid as long as `_library` is loaded, which is as long as this
/// value lives; the struct is only used on the camera thread.
pub(crate) struct MesaLibrary {
    pub(crate) open_eth: OpenEth,
    pub(crate) open_usb: OpenUsb,
    pub(crate) close: Close,
    pub(crate) set_mode: SetMode,
    pub(crate) acquire: Acquire,
    pub(crate) get_rows: GetSize,
    pub(crate) get_cols: GetSize,
    pub(crate) get_image: GetImage,
    pub(crate) coord_trf_flt: CoordTrfFlt,
    pub(crate) set_integration_time: SetIntegrationTime,
    pub(crate) set_modulation_frequency: SetModulationFrequency,
    pub(crate) set_amplitude_threshold: SetAmplitudeThreshold,
    pub(crate) set_auto_exposure: SetAutoExposure,
    pub(crate) get_device_string: GetDeviceString,
    pub(crate) set_timeout: SetTimeout,
    path: PathBuf,
    _library: Library,
}

impl MesaLibrary {
    /// Loads the library at `path` (a bare file name is searched on the loader path) and
    /// resolves every symbol.
    pub(crate) fn load(path: &Path) -> Result<Self, Sr4000Error> {
        // SAFETY: loading runs the library's initialisers; libmesasr's are the vendor's own,
        // and the library is only ever loaded from the path the operator configured.
        let library = unsafe { Library::new(path) }.map_err(|e| Sr4000Error::LibraryNotFound {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        /// Resolves one symbol as a function pointer of the declared type.
        fn symbol<T: Copy>(
            library: &Library,
            path: &Path,
            name: &'static str,
        ) -> Result<T, Sr4000Error> {
            // SAFETY: `T` is the function type declared in libMesaSR.h for `name` (see the
            // module docs); the pointer is used only while `library` stays loaded.
            unsafe { library.get::<T>(name.as_bytes()) }
                .map(|s| *s)
                .map_err(|_| Sr4000Error::MissingSymbol {
                    library: path.to_owned(),
                    symbol: name,
                })
        }
        Ok(MesaLibrary {
            open_eth: symbol(&library, path, "SR_OpenETH")?,
            open_usb: symbol(&library, path, "SR_OpenUSB")?,
            close: symbol(&library, path, "SR_Close")?,
            set_mode: symbol(&library, path, "SR_SetMode")?,
            acquire: symbol(&library, path, "SR_Acquire")?,
            get_rows: symbol(&library, path, "SR_GetRows")?,
            get_cols: symbol(&library, path, "SR_GetCols")?,
            get_image: symbol(&library, path, "SR_GetImage")?,
            coord_trf_flt: symbol(&library, path, "SR_CoordTrfFlt")?,
            set_integration_time: symbol(&library, path, "SR_SetIntegrationTime")?,
            set_modulation_frequency: symbol(&library, path, "SR_SetModulationFrequency")?,
            set_amplitude_threshold: symbol(&library, path, "SR_SetAmplitudeThreshold")?,
            set_auto_exposure: symbol(&library, path, "SR_SetAutoExposure")?,
            get_device_string: symbol(&library, path, "SR_GetDeviceString")?,
            set_timeout: symbol(&library, path, "SR_SetTimeout")?,
            path: path.to_owned(),
            _library: library,
        })
    }

    /// Where the library was loaded from (as configured).
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }
}
