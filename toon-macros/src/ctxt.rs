//! Collects every error of one macro invocation, so all of them are reported at once,
//! and carries what the parse of one function needs to know throughout its body.

use proc_macro2::TokenStream;
use std::cell::RefCell;
use std::fmt::Display;

/// Error collector (after serde_derive's `Ctxt`): every error is recorded here, and
/// [`Ctxt::check`] must be called before it is dropped, so none can be lost.
pub struct Ctxt {
    /// `None` once checked.
    errors: RefCell<Option<Vec<syn::Error>>>,
}

impl Default for Ctxt {
    fn default() -> Self {
        Ctxt {
            errors: RefCell::new(Some(Vec::new())),
        }
    }
}

impl Drop for Ctxt {
    fn drop(&mut self) {
        if !std::thread::panicking() && self.errors.borrow().is_some() {
            panic!("a Ctxt was dropped without check(): its errors would be lost");
        }
    }
}

impl Ctxt {
    /// Records an error at the tokens of `at`.
    pub fn error_spanned_by<T: quote::ToTokens, M: Display>(&self, at: T, message: M) {
        self.record(syn::Error::new_spanned(at, message));
    }

    /// Records an error at `span`.
    pub fn error_at<M: Display>(&self, span: proc_macro2::Span, message: M) {
        self.record(syn::Error::new(span, message));
    }

    fn record(&self, error: syn::Error) {
        self.errors
            .borrow_mut()
            .as_mut()
            .expect("no error is recorded after check()")
            .push(error);
    }

    /// How many errors have been recorded so far.
    pub fn error_count(&self) -> usize {
        self.errors.borrow().as_ref().map_or(0, Vec::len)
    }

    /// All errors as `compile_error!` tokens, or `None` when there were none.
    pub fn check(self) -> Option<TokenStream> {
        let errors = self.errors.borrow_mut().take().unwrap_or_default();
        if errors.is_empty() {
            return None;
        }
        Some(errors.into_iter().map(|e| e.to_compile_error()).collect())
    }
}
