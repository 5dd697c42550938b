//! One declaration of a pass's resources: the generator writes the WGSL `@binding` lines from
//! it, and `ssdo-wgpu` builds the bind group layout and binds resources by name from the same
//! list, so the two sides cannot disagree on a binding number.

use serde::Serialize;

/// How a shader reads a sampled texture (`textureLoad` only, never a sampler).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Sample {
    /// `texture_2d<f32>`: any float format (bound as unfilterable).
    Float,
    /// `texture_2d<u32>`.
    Uint,
}

/// The format of a write-only storage texture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StorageFormat {
    /// `rgba32float`.
    Rgba32Float,
    /// `rgba16float`.
    Rgba16Float,
    /// `rgba32uint`.
    Rgba32Uint,
}

impl StorageFormat {
    /// The WGSL texel format token.
    pub fn wgsl(self) -> &'static str {
        match self {
            StorageFormat::Rgba32Float => "rgba32float",
            StorageFormat::Rgba16Float => "rgba16float",
            StorageFormat::Rgba32Uint => "rgba32uint",
        }
    }
}

/// What one binding holds, as the WGSL declares it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub enum Resource {
    /// `var<uniform> name: T`.
    Uniform(String),
    /// `var name: texture_2d<T>` (or `texture_2d_array<T>`).
    Texture {
        /// Texel type.
        sample: Sample,
        /// Whether it is a 2D array.
        array: bool,
    },
    /// `var name: texture_storage_2d<F, write>` (or `texture_storage_2d_array`).
    StorageTexture {
        /// Texel format.
        format: StorageFormat,
        /// Whether it is a 2D array.
        array: bool,
    },
    /// `var<storage, read> name: array<T>` (`write`: `read_write`).
    Storage {
        /// Element type.
        element: String,
        /// Whether the shader writes it.
        write: bool,
    },
}

impl Resource {
    /// The declaration after `@group(0) @binding(i) `, for a variable called `name`.
    fn wgsl(&self, name: &str) -> String {
        let dims = |array: bool| if array { "2d_array" } else { "2d" };
        match self {
            Resource::Uniform(ty) => format!("var<uniform> {name}: {ty};"),
            Resource::Texture { sample, array } => {
                let t = match sample {
                    Sample::Float => "f32",
                    Sample::Uint => "u32",
                };
                format!("var {name}: texture_{}<{t}>;", dims(*array))
            }
            Resource::StorageTexture { format, array } => format!(
                "var {name}: texture_storage_{}<{}, write>;",
                dims(*array),
                format.wgsl()
            ),
            Resource::Storage { element, write } => {
                let access = if *write { "read_write" } else { "read" };
                format!("var<storage, {access}> {name}: array<{element}>;")
            }
        }
    }
}

/// One binding of group 0: its variable's name, what it holds and a note for the reader.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Binding {
    /// The WGSL variable's name, and the name the host binds it by.
    pub name: String,
    /// What it holds.
    pub resource: Resource,
    /// One line for the generated WGSL's reader (empty: none).
    pub note: &'static str,
}

/// The bindings of one pass, in binding order: binding `i` is the `i`-th entry.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct Bindings {
    list: Vec<Binding>,
}

impl Bindings {
    /// No bindings yet.
    pub fn new() -> Self {
        Self::default()
    }

    fn push(mut self, name: impl Into<String>, resource: Resource) -> Self {
        self.list.push(Binding {
            name: name.into(),
            resource,
            note: "",
        });
        self
    }

    /// Adds a uniform buffer of WGSL type `ty`.
    pub fn uniform(self, name: impl Into<String>, ty: &str) -> Self {
        self.push(name, Resource::Uniform(ty.into()))
    }

    /// Adds a `texture_2d<f32>`.
    pub fn texture(self, name: impl Into<String>) -> Self {
        let resource = Resource::Texture {
            sample: Sample::Float,
            array: false,
        };
        self.push(name, resource)
    }

    /// Adds a `texture_2d_array` of `sample` texels.
    pub fn texture_array(self, name: impl Into<String>, sample: Sample) -> Self {
        self.push(
            name,
            Resource::Texture {
                sample,
                array: true,
            },
        )
    }

    /// Adds a write-only storage texture (`array`: a 2D array).
    pub fn storage_texture(
        self,
        name: impl Into<String>,
        format: StorageFormat,
        array: bool,
    ) -> Self {
        self.push(name, Resource::StorageTexture { format, array })
    }

    /// Adds a read-only storage buffer of `array<element>`.
    pub fn read(self, name: impl Into<String>, element: &str) -> Self {
        let resource = Resource::Storage {
            element: element.into(),
            write: false,
        };
        self.push(name, resource)
    }

    /// Adds a read-write storage buffer of `array<element>`.
    pub fn read_write(self, name: impl Into<String>, element: &str) -> Self {
        let resource = Resource::Storage {
            element: element.into(),
            write: true,
        };
        self.push(name, resource)
    }

    /// Adds a storage buffer the shader writes when `write`, else only reads.
    pub fn storage(self, name: impl Into<String>, element: &str, write: bool) -> Self {
        if write {
            self.read_write(name, element)
        } else {
            self.read(name, element)
        }
    }

    /// Sets the note of the binding added last.
    pub fn note(mut self, note: &'static str) -> Self {
        if let Some(last) = self.list.last_mut() {
            last.note = note;
        }
        self
    }

    /// Adds `then`'s bindings when `cond`.
    pub fn when(self, cond: bool, then: impl FnOnce(Self) -> Self) -> Self {
        if cond { then(self) } else { self }
    }

    /// The bindings in binding order.
    pub fn iter(&self) -> impl Iterator<Item = &Binding> {
        self.list.iter()
    }

    /// The number of bindings.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The binding number of `name`.
    pub fn index(&self, name: &str) -> Option<u32> {
        self.list
            .iter()
            .position(|b| b.name == name)
            .map(|i| i as u32)
    }

    /// The storage buffers among them (what `max_storage_buffers_per_shader_stage` counts).
    pub fn storage_buffers(&self) -> u32 {
        let n = self.list.iter();
        n.filter(|b| matches!(b.resource, Resource::Storage { .. }))
            .count() as u32
    }

    /// The WGSL declarations, one line each (after its note, if any).
    pub fn wgsl(&self) -> String {
        let mut out = String::new();
        for (i, b) in self.list.iter().enumerate() {
            if !b.note.is_empty() {
                out.push_str(&format!("// {}\n", b.note));
            }
            let decl = b.resource.wgsl(&b.name);
            out.push_str(&format!("@group(0) @binding({i}) {decl}\n"));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bindings_are_numbered_in_order_and_declared_as_wgsl() {
        let b = Bindings::new()
            .uniform("params", "SsdoParams")
            .texture("nd0")
            .note("normal + depth")
            .when(false, |b| b.texture("skipped"))
            .storage_texture("dst", StorageFormat::Rgba32Uint, true)
            .read_write("out", "vec2<u32>");
        assert_eq!(b.len(), 4);
        assert_eq!(b.index("dst"), Some(2));
        assert_eq!(b.index("skipped"), None);
        assert_eq!(b.storage_buffers(), 1);
        assert_eq!(
            b.wgsl(),
            "@group(0) @binding(0) var<uniform> params: SsdoParams;\n\
             // normal + depth\n\
             @group(0) @binding(1) var nd0: texture_2d<f32>;\n\
             @group(0) @binding(2) var dst: texture_storage_2d_array<rgba32uint, write>;\n\
             @group(0) @binding(3) var<storage, read_write> out: array<vec2<u32>>;\n"
        );
    }
}
