// The explorer's client-side callbacks (Dash serves assets/ and loads this file with the page).
window.dash_clientside = Object.assign({}, window.dash_clientside, {
  explorer: {
    // A figure drawn while its view was hidden has Plotly's default width (700 px): once the
    // view shows, a resize event lets every responsive figure take its container's width.
    resizeShown: function (style) {
      if (style && style.display !== "none") {
        window.requestAnimationFrame(() => window.dispatchEvent(new Event("resize")));
      }
      return null;
    },
  },
});
