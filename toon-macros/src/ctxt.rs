//! Collects every error of one macro invocation, so all of them are reported at once.

use proc_macro2::TokenStream;
use std::cell::RefCell;
use std::fmt::Display;

/// Error collector (after serde_derive's `Ctxt`).
#[derive(Default)]
pub struct Ctxt {
    errors: RefCell<Vec<syn::Error>>,
}

impl Ctxt {
    /// Records an error at the tokens of `at`.
    pub fn error_spanned_by<T: quote::ToTokens, M: Display>(&self, at: T, message: M) {
        self.errors
            .borrow_mut()
            .push(syn::Error::new_spanned(at, message));
    }

    /// Records an error at `span`.
    pub fn error_at<M: Display>(&self, span: proc_macro2::Span, message: M) {
        self.errors
            .borrow_mut()
            .push(syn::Error::new(span, message));
    }

    /// All errors as `compile_error!` tokens, or `None` when there were none.
    pub fn check(self) -> Option<TokenStream> {
        let errors = self.errors.into_inner();
        if errors.is_empty() {
            return None;
        }
        Some(errors.into_iter().map(|e| e.to_compile_error()).collect())
    }
}
