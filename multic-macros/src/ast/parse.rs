//! Parsing the top level: the kernels of one invocation, each one's attributes, name,
//! parameters and result types; the body is `body.rs`'s.

use super::body::parse_block;
use super::tokens::parse_type;
use super::*;
use syn::parse::{Parse, ParseStream};
use syn::{Ident, Token};

impl Parse for Kernels {
    fn parse(input: ParseStream<'_>) -> syn::Result<Kernels> {
        let mut fns = Vec::new();
        while !input.is_empty() {
            fns.push(input.parse()?);
        }
        Ok(Kernels { fns })
    }
}

impl Parse for KernelFn {
    fn parse(input: ParseStream<'_>) -> syn::Result<KernelFn> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        input.parse::<Token![fn]>()?;
        let name: Ident = input.parse()?;
        let content;
        syn::parenthesized!(content in input);
        let mut params = Vec::new();
        while !content.is_empty() {
            let pname: Ident = content.parse()?;
            content.parse::<Token![:]>()?;
            let inout = content.peek(Token![mut]);
            if inout {
                content.parse::<Token![mut]>()?;
            }
            let ty = parse_type(&content, true)?;
            if inout && !matches!(ty, TyAst::Multi(..)) {
                return Err(syn::Error::new(
                    pname.span(),
                    "only a multi parameter can be `mut`: write `mut multi T`",
                ));
            }
            params.push(Param { name: pname, ty, inout });
            if content.is_empty() {
                break;
            }
            content.parse::<Token![,]>()?;
        }
        let (ret, ret_sp) = if input.peek(Token![->]) {
            let arrow = input.parse::<Token![->]>()?;
            let sp = SrcRange::one(arrow.spans[0]);
            if input.peek(syn::token::Paren) {
                let inner;
                let paren = syn::parenthesized!(inner in input);
                let mut tys = Vec::new();
                while !inner.is_empty() {
                    tys.push(parse_type(&inner, true)?);
                    if inner.is_empty() {
                        break;
                    }
                    inner.parse::<Token![,]>()?;
                }
                (Some(tys), sp.to(SrcRange::one(paren.span.close())))
            } else {
                let t = parse_type(input, true)?;
                let tsp = ty_sp(&t);
                (Some(vec![t]), sp.to(tsp))
            }
        } else {
            (None, SrcRange::one(name.span()))
        };
        let body = parse_block(input)?;
        let _ = ret_sp;
        Ok(KernelFn { attrs, vis, name, params, ret, body })
    }
}
