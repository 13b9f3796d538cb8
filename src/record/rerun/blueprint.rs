//! A Rerun blueprint written directly with the blueprint archetypes, so that views can carry
//! properties (the legend corner) that the SDK's `rerun::blueprint` builder does
//! not expose in Rust. The layout is the same tree of containers and views the viewer reads:
//! `viewport` → `container/<id>` → `view/<id>` with `view/<id>/ViewContents` and
//! `view/<id>/<Property>`.

use rerun::blueprint::components::{
    ColumnShare, ContainerKind, Corner2D, IncludedContent, PanelState, QueryExpression,
    RootContainer, RowShare, TimelineName, ViewClass,
};
use rerun::components::{Name, Visible};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PanelBlueprint, PlotLegend, TimePanelBlueprint, ViewBlueprint,
    ViewContents, ViewportBlueprint,
};
use uuid::Uuid;

use rerun::{
    AsComponents, EntityPath, RecordingStream, RecordingStreamBuilder, RecordingStreamResult,
    SerializedComponentBatch,
};

/// A view or a container of the layout.
pub enum Node {
    View {
        /// `2D`, `3D`, `TimeSeries`, `TextDocument`, `TextLog`, ...
        class: &'static str,
        name: String,
        origin: EntityPath,
        properties: Vec<(&'static str, Vec<SerializedComponentBatch>)>,
    },
    Container {
        kind: ContainerKind,
        name: Option<String>,
        children: Vec<Node>,
        /// Column shares (horizontal) or row shares (vertical); empty for equal.
        shares: Vec<f32>,
    },
}

impl Node {
    /// A view of the entities under `origin`.
    pub fn view(class: &'static str, name: impl Into<String>, origin: EntityPath) -> Self {
        Node::View {
            class,
            name: name.into(),
            origin,
            properties: Vec::new(),
        }
    }

    /// Sets a view property archetype (e.g. `PlotLegend`); ignored on containers.
    pub fn with(mut self, name: &'static str, property: &dyn AsComponents) -> Self {
        if let Node::View { properties, .. } = &mut self {
            properties.push((name, property.as_serialized_batches()));
        }
        self
    }

    /// A time-series legend in `corner`.
    pub fn legend(self, corner: Corner2D) -> Self {
        self.with(
            "PlotLegend",
            &PlotLegend::new().with_corner(corner).with_visible(true),
        )
    }

    pub fn horizontal(children: Vec<Node>, shares: Vec<f32>) -> Self {
        Node::Container {
            kind: ContainerKind::Horizontal,
            name: None,
            children,
            shares,
        }
    }

    pub fn vertical(children: Vec<Node>, shares: Vec<f32>) -> Self {
        Node::Container {
            kind: ContainerKind::Vertical,
            name: None,
            children,
            shares,
        }
    }

    pub fn tabs(children: Vec<Node>) -> Self {
        Node::Container {
            kind: ContainerKind::Tabs,
            name: None,
            children,
            shares: Vec::new(),
        }
    }
}

/// Deterministic UUIDs (version-4 layout) for the blueprint's views and containers: the seed
/// and a counter as the "random" bytes, so the same layout of the same recording gets the same
/// ids every time.
struct Ids {
    seed: u64,
    next: u64,
}

impl Ids {
    fn next(&mut self) -> Uuid {
        self.next += 1;
        let mut b = [0u8; 16];
        b[..8].copy_from_slice(&self.seed.to_be_bytes());
        b[8..].copy_from_slice(&self.next.to_be_bytes());
        uuid::Builder::from_random_bytes(b).into_uuid()
    }
}

/// Logs `node` and its children; returns its blueprint path and id.
fn log_node(
    bp: &RecordingStream,
    ids: &mut Ids,
    node: &Node,
) -> RecordingStreamResult<(String, Uuid)> {
    let id = ids.next();
    match node {
        Node::View {
            class,
            name,
            origin,
            properties,
        } => {
            let path = format!("view/{id}");
            bp.log(
                format!("{path}/ViewContents"),
                &ViewContents::new([QueryExpression("$origin/**".into())]),
            )?;
            bp.log(
                path.as_str(),
                &ViewBlueprint::new(ViewClass((*class).into()))
                    .with_display_name(Name(name.clone().into()))
                    .with_space_origin(origin.to_string())
                    .with_visible(Visible(true.into())),
            )?;
            for (prop, batches) in properties {
                bp.log_serialized_batches(
                    format!("{path}/{prop}"),
                    false,
                    batches.iter().cloned(),
                )?;
            }
            Ok((path, id))
        }
        Node::Container {
            kind,
            name,
            children,
            shares,
        } => {
            let mut contents = Vec::new();
            for child in children {
                let (p, _) = log_node(bp, ids, child)?;
                contents.push(IncludedContent(p.as_str().into()));
            }
            let mut arch = ContainerBlueprint::new(*kind)
                .with_contents(contents)
                .with_visible(Visible(true.into()));
            if let Some(name) = name {
                arch = arch.with_display_name(Name(name.clone().into()));
            }
            if !shares.is_empty() {
                arch = match kind {
                    ContainerKind::Horizontal => {
                        arch.with_col_shares(shares.iter().map(|s| ColumnShare((*s).into())))
                    }
                    _ => arch.with_row_shares(shares.iter().map(|s| RowShare((*s).into()))),
                };
            }
            let path = format!("container/{id}");
            bp.log(path.as_str(), &arch)?;
            Ok((path, id))
        }
    }
}

/// Sends the layout `root` as the active and default blueprint of `rec`'s application, with
/// the side panels collapsed and the time panel on `timeline`.
pub fn send(
    rec: &RecordingStream,
    app_id: &'static str,
    blueprint_id: &str,
    seed: u64,
    root: &Node,
    timeline: &str,
) -> RecordingStreamResult<()> {
    let (bp, storage) = RecordingStreamBuilder::new(app_id)
        .recording_id(blueprint_id)
        .blueprint()
        .memory()?;
    bp.set_time_sequence("blueprint", 0);
    let mut ids = Ids { seed, next: 0 };
    let (_, root_id) = log_node(&bp, &mut ids, root)?;
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(root_id.into_bytes().into()))
            .with_auto_layout(false)
            .with_auto_views(false),
    )?;
    bp.log(
        "blueprint_panel",
        &PanelBlueprint::new().with_state(PanelState::Collapsed),
    )?;
    bp.log(
        "selection_panel",
        &PanelBlueprint::new().with_state(PanelState::Collapsed),
    )?;
    bp.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TimelineName(timeline.into())),
    )?;
    let msgs = storage.take();
    let Some(store_id) = msgs.iter().find_map(|m| match m {
        LogMsg::SetStoreInfo(info) => Some(info.info.store_id.clone()),
        _ => None,
    }) else {
        return Ok(());
    };
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id: store_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_valid_version_4_uuids_and_deterministic() {
        let mut ids = Ids { seed: 7, next: 0 };
        let first = ids.next();
        assert_eq!(first.get_version(), Some(uuid::Version::Random));
        assert_eq!(first.get_variant(), uuid::Variant::RFC4122);
        // The bytes as they were laid out by hand before the crate: seed, counter, version and
        // variant bits.
        assert_eq!(first.to_string(), "00000000-0000-4007-8000-000000000001");
        assert_ne!(first, ids.next());
        let mut again = Ids { seed: 7, next: 0 };
        assert_eq!(again.next(), first);
    }
}
