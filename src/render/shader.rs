//! The skeleton shader as naga IR, built in code: `skeleton.wgsl` is its
//! readable source, and the test below pins that this builder makes the same
//! module naga's WGSL front end parses from it.
//!
//! Why not hand wgpu the WGSL text: wgpu then links naga's WGSL front end
//! (parser, lowerer, error reporting) into the wasm for the WebGL2 path, the
//! largest single part of the GPU stack, to parse these 20 lines once. With
//! `ShaderSource::Naga` wgpu-core validates this module and writes GLSL on
//! WebGL2, and wgpu's WebGPU backend writes it out as WGSL for the browser
//! (naga's small WGSL back end) — both paths skip the front end.
//! The module is tiny and fixed, so building it by hand is smaller than
//! deserialising it (which would link serde code for all of naga's IR).

use naga::{
    Binding, BuiltIn, EntryPoint, Expression, Function, FunctionArgument, FunctionResult,
    Interpolation, Literal, Module, Range, Sampling, Scalar, ShaderStage, Span, Statement,
    StructMember, Type, TypeInner, VectorSize,
};

/// `@location(n)` for a float value, with the interpolation WGSL implies
/// (perspective, centre) spelled out as naga's front end records it.
fn location(location: u32) -> Option<Binding> {
    Some(Binding::Location {
        location,
        interpolation: Some(Interpolation::Perspective),
        sampling: Some(Sampling::Center),
        blend_src: None,
        per_primitive: false,
    })
}

/// The module of `skeleton.wgsl`: `vs_main` passes an NDC position and an
/// RGBA colour through, `fs_main` writes the colour.
pub fn skeleton_module() -> Module {
    let mut module = Module::default();
    let vector = |size| TypeInner::Vector {
        size,
        scalar: Scalar::F32,
    };
    let vec4 = module.types.insert(
        Type {
            name: None,
            inner: vector(VectorSize::Quad),
        },
        Span::UNDEFINED,
    );
    let vertex_out = module.types.insert(
        Type {
            name: Some("VertexOut".into()),
            inner: TypeInner::Struct {
                members: vec![
                    StructMember {
                        name: Some("position".into()),
                        ty: vec4,
                        binding: Some(Binding::BuiltIn(BuiltIn::Position { invariant: false })),
                        offset: 0,
                    },
                    StructMember {
                        name: Some("color".into()),
                        ty: vec4,
                        binding: location(0),
                        offset: 16,
                    },
                ],
                span: 32,
            },
        },
        Span::UNDEFINED,
    );
    let vec3 = module.types.insert(
        Type {
            name: None,
            inner: vector(VectorSize::Tri),
        },
        Span::UNDEFINED,
    );

    // vs_main: return VertexOut(vec4<f32>(position_ndc, 1.0), color);
    let mut vs = Function {
        name: Some("vs_main".into()),
        arguments: vec![
            FunctionArgument {
                name: Some("position_ndc".into()),
                ty: vec3,
                binding: location(0),
            },
            FunctionArgument {
                name: Some("color".into()),
                ty: vec4,
                binding: location(1),
            },
        ],
        result: Some(FunctionResult {
            ty: vertex_out,
            binding: None,
        }),
        ..Function::default()
    };
    let position_ndc = vs
        .expressions
        .append(Expression::FunctionArgument(0), Span::UNDEFINED);
    let color = vs
        .expressions
        .append(Expression::FunctionArgument(1), Span::UNDEFINED);
    vs.named_expressions
        .insert(position_ndc, "position_ndc".into());
    vs.named_expressions.insert(color, "color".into());
    let one = vs
        .expressions
        .append(Expression::Literal(Literal::F32(1.0)), Span::UNDEFINED);
    let position = vs.expressions.append(
        Expression::Compose {
            ty: vec4,
            components: vec![position_ndc, one],
        },
        Span::UNDEFINED,
    );
    let out = vs.expressions.append(
        Expression::Compose {
            ty: vertex_out,
            components: vec![position, color],
        },
        Span::UNDEFINED,
    );
    vs.body.push(
        Statement::Emit(Range::new_from_bounds(position, out)),
        Span::UNDEFINED,
    );
    vs.body
        .push(Statement::Return { value: Some(out) }, Span::UNDEFINED);

    // fs_main: return in.color;
    let mut fs = Function {
        name: Some("fs_main".into()),
        arguments: vec![FunctionArgument {
            name: Some("in".into()),
            ty: vertex_out,
            binding: None,
        }],
        result: Some(FunctionResult {
            ty: vec4,
            binding: location(0),
        }),
        ..Function::default()
    };
    let input = fs
        .expressions
        .append(Expression::FunctionArgument(0), Span::UNDEFINED);
    fs.named_expressions.insert(input, "in".into());
    let in_color = fs.expressions.append(
        Expression::AccessIndex {
            base: input,
            index: 1,
        },
        Span::UNDEFINED,
    );
    fs.body.push(
        Statement::Emit(Range::new_from_bounds(in_color, in_color)),
        Span::UNDEFINED,
    );
    fs.body.push(
        Statement::Return {
            value: Some(in_color),
        },
        Span::UNDEFINED,
    );

    let entry_point = |name: &str, stage, function| EntryPoint {
        name: name.into(),
        stage,
        early_depth_test: None,
        workgroup_size: [0; 3],
        workgroup_size_overrides: None,
        function,
        mesh_info: None,
        task_payload: None,
        incoming_ray_payload: None,
    };
    module
        .entry_points
        .push(entry_point("vs_main", ShaderStage::Vertex, vs));
    module
        .entry_points
        .push(entry_point("fs_main", ShaderStage::Fragment, fs));
    module
}

#[cfg(test)]
mod tests {
    use super::*;
    use naga::back::wgsl::{write_string, WriterFlags};
    use naga::valid::{Capabilities, ValidationFlags, Validator};

    /// WGSL as naga's back end writes a module: what the WebGPU backend
    /// hands the browser, and a canonical text to compare modules by.
    fn written(module: &Module) -> String {
        let info = Validator::new(ValidationFlags::all(), Capabilities::all())
            .validate(module)
            .unwrap_or_else(|e| panic!("module does not validate: {e:?}"));
        write_string(module, &info, WriterFlags::empty()).expect("wgsl out")
    }

    #[test]
    fn built_module_equals_the_parsed_skeleton_wgsl() {
        let parsed = naga::front::wgsl::parse_str(include_str!("skeleton.wgsl"))
            .unwrap_or_else(|e| panic!("skeleton.wgsl: {e}"));
        let built = skeleton_module();
        assert_eq!(written(&built), written(&parsed));
        // The text compares names, types, bindings and statements; the
        // expression arenas must match too (the GLSL path reads them).
        for (b, p) in built.entry_points.iter().zip(&parsed.entry_points) {
            assert_eq!(b.name, p.name);
            assert_eq!(b.stage, p.stage);
            assert_eq!(
                format!("{:?}", b.function.expressions),
                format!("{:?}", p.function.expressions),
                "{}",
                b.name
            );
            assert_eq!(
                format!("{:?}", b.function.arguments),
                format!("{:?}", p.function.arguments)
            );
            assert_eq!(
                format!("{:?}", b.function.result),
                format!("{:?}", p.function.result)
            );
        }
        assert_eq!(built.entry_points.len(), 2);
        assert_eq!(format!("{:?}", built.types), format!("{:?}", parsed.types));
    }

    #[test]
    fn written_wgsl_passes_colour_and_position_through() {
        let text = written(&skeleton_module());
        assert!(
            text.contains("@builtin(position) position: vec4<f32>"),
            "{text}"
        );
        assert!(text.contains("@location(0) color: vec4<f32>"), "{text}");
        assert!(text.contains("@location(1) color: vec4<f32>"), "{text}");
        assert!(
            text.contains("fn fs_main(in: VertexOut) -> @location(0) vec4<f32>"),
            "{text}"
        );
    }
}
