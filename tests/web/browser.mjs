// What the browser tests share: Debian's chromium under puppeteer-core, a page that collects its
// console errors, waits that report the page's state when they time out, the canvases' pixels.
import { join } from 'node:path';
import puppeteer from 'puppeteer-core';

const chromium = process.env.CHROMIUM ?? '/usr/bin/chromium';

/// A headless chromium with its profile under `work`, and a page of `height` px open at `url`;
/// `errors` collects the page's console errors and exceptions.
export async function openPage(work, url, height) {
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', `--user-data-dir=${join(work, 'chromium')}`],
  });
  const errors = [];
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height });
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url, { waitUntil: 'domcontentloaded' });
  return { browser, page, errors };
}

export async function waitFor(page, predicate, what, timeoutMs = 60000, arg = undefined) {
  try {
    await page.waitForFunction(predicate, { timeout: timeoutMs, polling: 50 }, arg);
  } catch (e) {
    const state = await page.evaluate(() => JSON.stringify(window.stereonav.state));
    throw new Error(`timed out waiting for ${what}; the page's state: ${state}`);
  }
}

/// The four canvases as data URLs: left image, disparity, local map, world map.
export const canvasPixels = (page) =>
  page.evaluate(() => ['left', 'disparity', 'local', 'world'].map((id) => document.getElementById(id).toDataURL()));
