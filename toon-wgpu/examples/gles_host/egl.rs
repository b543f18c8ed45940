//! An OpenGL ES 3 context with no window: EGL on Mesa's surfaceless platform.
//!
//! An app on a phone gets its context from the platform (`GLSurfaceView`, `GLKView`,
//! an EGL window surface); everything after this module is what it would do with it.
//! Without a display the context is made current with no surface at all
//! (`EGL_KHR_surfaceless_context`), and the picture goes into a framebuffer object.

use khronos_egl as egl;

use super::HostError;

/// `EGL_PLATFORM_SURFACELESS_MESA` (`EGL_MESA_platform_surfaceless`): a display that
/// needs no window system, for rendering offscreen on a headless machine.
const PLATFORM_SURFACELESS_MESA: egl::Enum = 0x31DD;

/// The EGL display and a current GLES 3 context on it, released on drop.
pub struct Headless {
    egl: egl::DynamicInstance<egl::EGL1_5>,
    display: egl::Display,
    context: egl::Context,
}

impl Headless {
    /// Loads `libEGL.so.1`, opens the surfaceless display, creates a GLES 3.0 (or newer)
    /// context, makes it current on this thread and loads the GL entry points.
    ///
    /// Every failure is [`HostError::NoGles`]: the machine cannot run the host at all.
    pub fn new() -> Result<(Headless, glow::Context), HostError> {
        let no_gles = |what: String| HostError::NoGles(what);
        // SAFETY: libEGL.so.1 is the system's EGL loader; the instance checks that it
        // exports every EGL 1.5 function before handing it out.
        let egl = unsafe { egl::DynamicInstance::<egl::EGL1_5>::load_required() }
            .map_err(|e| no_gles(format!("cannot load libEGL.so.1 (EGL 1.5): {e}")))?;
        // SAFETY: the surfaceless platform takes no native display, so the default
        // (null) one is the valid value.
        let display = unsafe {
            egl.get_platform_display(
                PLATFORM_SURFACELESS_MESA,
                egl::DEFAULT_DISPLAY,
                &[egl::ATTRIB_NONE],
            )
        }
        .map_err(|e| {
            no_gles(format!(
                "eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA) failed ({e:?}); \
                 Mesa's EGL has that platform"
            ))
        })?;
        egl.initialize(display)
            .map_err(|e| no_gles(format!("eglInitialize failed ({e:?})")))?;
        egl.bind_api(egl::OPENGL_ES_API)
            .map_err(|e| no_gles(format!("EGL has no OpenGL ES ({e:?})")))?;
        // No surface type is asked for (0 matches every config): nothing is drawn to
        // an EGL surface, and a surfaceless display has no window configs.
        let config = egl
            .choose_first_config(
                display,
                &[
                    egl::RENDERABLE_TYPE,
                    egl::OPENGL_ES3_BIT,
                    egl::SURFACE_TYPE,
                    0,
                    egl::NONE,
                ],
            )
            .map_err(|e| no_gles(format!("eglChooseConfig failed ({e:?})")))?
            .ok_or_else(|| no_gles("EGL offers no OpenGL ES 3 config".to_owned()))?;
        let context = egl
            .create_context(
                display,
                config,
                None,
                &[
                    egl::CONTEXT_MAJOR_VERSION,
                    3,
                    egl::CONTEXT_MINOR_VERSION,
                    0,
                    egl::NONE,
                ],
            )
            .map_err(|e| no_gles(format!("cannot create an OpenGL ES 3.0 context ({e:?})")))?;
        let headless = Headless {
            egl,
            display,
            context,
        };
        headless.make_current()?;
        // SAFETY: the context is current on this thread; EGL 1.5 returns core GL
        // functions from eglGetProcAddress as well as extensions.
        let gl = unsafe {
            glow::Context::from_loader_function(|name| {
                headless
                    .egl
                    .get_proc_address(name)
                    .map_or(std::ptr::null(), |f| f as *const std::ffi::c_void)
            })
        };
        Ok((headless, gl))
    }
}

impl Headless {
    /// Makes the context current on this thread again, in case another context was
    /// made current here since (a second host, or an app's own).
    pub fn make_current(&self) -> Result<(), HostError> {
        self.egl
            .make_current(self.display, None, None, Some(self.context))
            .map_err(|e| {
                HostError::NoGles(format!(
                    "cannot make the context current without a surface \
                     (EGL_KHR_surfaceless_context) ({e:?})"
                ))
            })
    }
}

impl Drop for Headless {
    /// Releases and destroys the context. The display is left initialized: EGL hands
    /// every caller in the process the same surfaceless display, and terminating it
    /// would take it away from contexts other threads still use.
    fn drop(&mut self) {
        let _ = self.egl.make_current(self.display, None, None, None);
        let _ = self.egl.destroy_context(self.display, self.context);
    }
}
